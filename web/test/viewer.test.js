// The viewer page (web/viewer/) in real headless chromium: levels appear while the stream
// is still arriving, the final level's screenshot has the mesh's silhouette, the slider
// goes back to older levels, a dropped file is decoded, a bad stream shows a message.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { launch } from './browser.js';

const SPOT = '/web/viewer/samples/spot.nmsh';
let b, page;

async function openViewer(src) {
  await page.goto(`${b.base}/web/viewer/?src=`);
  await page.evaluate(() => window.nmshViewer.ready);
  if (src) await page.evaluate((s) => { window.nmshViewer.load(s); }, src);
}

const viewerState = () => page.evaluate(() => JSON.parse(JSON.stringify(window.nmshViewer)));
const text = (sel) => page.$eval(sel, (e) => e.textContent);

before(async () => {
  b = await launch();
  page = await b.newPage();
});
after(async () => { await b?.close(); });

test('levelsAreShownWhileTheRestOfTheStreamIsStillArriving', async (t) => {
  // The server sends the stream up to the end of level 2's chunk, then holds the rest.
  const ends = await (async () => {
    await page.goto(`${b.base}/web/test/harness.html`);
    await page.waitForFunction(() => window.checksReady === true);
    return page.evaluate(async (u) => window.checks.chunkEnds(new Uint8Array(await (await fetch(u)).arrayBuffer())), SPOT);
  })();
  const levelEnds = ends.filter((c) => c.type === 'B' || c.type === 'L').map((c) => c.end);
  const total = ends[ends.length - 1].end;
  await openViewer(`${SPOT}?hold=${levelEnds[2]}&key=spot`);
  await page.waitForFunction(() => window.nmshViewer.levels.length === 3 && window.nmshViewer.levels[2].drawnAt !== null);
  let s = await viewerState();
  assert.equal(s.received, levelEnds[2]);
  assert.equal(s.done, false);
  assert.deepEqual(s.levels.map((l) => l.level), [0, 1, 2]);
  assert.ok(s.levels.every((l) => l.receivedAtDraw <= levelEnds[2]), 'drawn before the rest arrived');
  assert.match(await text('#o-level'), /^2 of 3 \(streaming\)$/);
  assert.equal(await text('#o-triangles'), s.header.levels[2].triangles.toLocaleString('en-US'));
  assert.equal(await text('#o-bytes'), `${levelEnds[2].toLocaleString('en-US')} / ${total.toLocaleString('en-US')}`);
  await page.evaluate(() => fetch('/__release?key=spot'));
  await page.waitForFunction(() => window.nmshViewer.done && window.nmshViewer.levels.every((l) => l.drawnAt !== null));
  s = await viewerState();
  assert.deepEqual(s.levels.map((l) => [l.level, l.vertices, l.triangles]),
    s.header.levels.map((c, k) => [k, c.vertices, c.triangles]));
  assert.equal(s.error, null);
  assert.equal(await text('#o-level'), '3 of 3');
  // The page is cross-origin isolated (web/serve.js), so its worker runs the threaded build.
  assert.deepEqual(await page.evaluate(() => [self.crossOriginIsolated, window.nmshViewer.threads]), [true, 2]);
  for (const l of s.levels)
    t.diagnostic(`level ${l.level}: decoded ${(l.decodedAt - l.arrivedAt).toFixed(1)} ms, on screen ${(l.drawnAt - l.arrivedAt).toFixed(1)} ms after its last byte arrived`);
});

// The viewer's screenshot of src's final level against a software rasterization of the
// decoded float64 mesh through the viewer's world-to-clip matrix, and the same mesh seen
// from the side (the mask must depend on the geometry and view).
async function silhouette(t, src) {
  await openViewer(src);
  await page.waitForFunction(() => window.nmshViewer.done && window.nmshViewer.levels.at(-1)?.drawnAt != null);
  await page.evaluate(() => new Promise((ok) => requestAnimationFrame(() => requestAnimationFrame(ok))));
  const png = await page.screenshot({ encoding: 'base64' });
  const r = await page.evaluate(async (png, src) => {
    const { expectedMask, screenshotMask, compareMasks } = await import('/web/test/silhouette.js');
    const { BACKGROUND } = await import('/web/viewer/renderer.js');
    const { decodeAll } = await import('/web/nmsh.js');
    const { levels } = await decodeAll(new Uint8Array(await (await fetch(src)).arrayBuffer()));
    const shot = await screenshotMask(png, BACKGROUND);
    const last = levels.at(-1), mvp = window.nmshViewer.mvp();
    const want = expectedMask(last.positions, last.indices, mvp, shot.width, shot.height);
    const turned = mvp.slice();
    [turned[0], turned[8]] = [turned[8], turned[0]];
    [turned[1], turned[9]] = [turned[9], turned[1]];
    [turned[3], turned[11]] = [turned[11], turned[3]];
    const other = expectedMask(last.positions, last.indices, turned, shot.width, shot.height);
    const exclude = ['#overlay', '#hint'].map((s) => document.querySelector(s).getBoundingClientRect().toJSON());
    return { match: compareMasks(shot, want, exclude), wrongView: compareMasks(shot, other, exclude) };
  }, png, src);
  t.diagnostic(`silhouette: ${JSON.stringify(r)}`);
  assert.ok(r.match.shotOn > 0.05 * r.match.cells, 'the screenshot shows a mesh');
  assert.ok(r.match.shotOn < 0.8 * r.match.cells, 'the screenshot is not all mesh');
  assert.ok(r.match.iou > 0.9, `silhouette IoU ${r.match.iou}`);
  assert.ok(r.wrongView.iou < 0.8, 'a different view would not match');
}

test('finalLevelScreenshotHasTheMeshSilhouette', (t) => silhouette(t, SPOT));

// A model 1e7 from the origin: drawn from float32 positions relative to the level's origin
// with the origin as model translation (in float64 matrices); absolute float32 coordinates
// 1 apart would shred the 7.7-unit fandisk.
test('aModelFarFromTheOriginIsDrawnAsPreciselyAsOneNearIt', (t) => silhouette(t, '/web/test/far/fandisk-1e7.nmsh'));

test('sliderGoesBackToAnyDecodedLevel', async () => {
  await openViewer(SPOT);
  await page.waitForFunction(() => window.nmshViewer.done && window.nmshViewer.levels.length === 4);
  const header = (await viewerState()).header;
  for (const k of [0, 2, 1, 3]) {
    await page.$eval('#slider', (e, k) => { e.value = String(k); e.dispatchEvent(new Event('input')); }, k);
    await page.waitForFunction((k) => window.nmshViewer.shown === k, {}, k);
    assert.equal(await text('#o-level'), `${k} of 3`);
    assert.equal(await text('#o-vertices'), header.levels[k].vertices.toLocaleString('en-US'));
  }
});

test('droppedFileIsDecoded', async () => {
  await openViewer('');
  await page.evaluate(async (src) => {
    const bytes = await (await fetch(src)).arrayBuffer();
    const dt = new DataTransfer();
    dt.items.add(new File([bytes], 'dropped-spot.nmsh'));
    document.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, SPOT);
  await page.waitForFunction(() => window.nmshViewer.done);
  const s = await viewerState();
  assert.equal(s.file, 'dropped-spot.nmsh');
  assert.equal(s.levels.length, 4);
  assert.equal(await text('#o-file'), 'dropped-spot.nmsh');
});

test('badStreamsShowAnErrorMessageOnThePage', async () => {
  const cases = [
    ['/corpus/golden/invalid/level-payload-bit-flip.nmsh', /^Error: ChecksumMismatch: level 1 chunk: checksum mismatch/, [0]],
    ['/corpus/golden/invalid/missing-end-chunk.nmsh', /^Error: Truncated: .*stream ends early/, [0, 1, 2, 3]],
    ['/corpus/golden/invalid/bad-magic.nmsh', /^Error: BadMagic: /, []],
    ['/corpus/golden/no-such-file.nmsh', /^Error: cannot fetch .*HTTP 404/, []],
  ];
  for (const [src, want, levels] of cases) {
    await openViewer(src);
    await page.waitForSelector('#error:not([hidden])');
    assert.match(await text('#error'), want, src);
    assert.equal(await page.$eval('#error', (e) => getComputedStyle(e).display !== 'none' && e.offsetHeight > 0), true);
    // A stream that fails in level 1 still shows its base mesh under the message.
    const s = await viewerState();
    assert.equal(s.done, false, src);
    assert.deepEqual(s.levels.map((l) => l.level), levels, src);
  }
});
