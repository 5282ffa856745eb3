// The WASM decoder in real headless chromium: golden hashes identical to the native
// decoder's (corpus/golden/hashes.txt, hash computed in JS), every prefix yields exactly
// its complete levels, typed errors on the invalid golden files, and the Web Worker path.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import { launch } from './browser.js';
import { parseGoldenHashes } from './golden-hash.js';

const ROOT = new URL('../../', import.meta.url);
let b, page;

before(async () => {
  b = await launch();
  page = await b.newPage();
  await page.goto(`${b.base}/web/test/harness.html`);
  await page.waitForFunction(() => window.checksReady === true);
});
after(async () => { await b?.close(); });

test('goldenStreamsDecodeBitIdenticallyToTheNativeDecoder', async () => {
  const golden = parseGoldenHashes(readFileSync(new URL('corpus/golden/hashes.txt', ROOT), 'utf8'));
  const got = await page.evaluate(() => window.checks.goldenHashes());
  let compared = 0;
  for (const [file, levels] of golden) {
    assert.ok(got[file], `${file} decoded`);
    assert.equal(got[file].length, levels.length, `${file}: level count`);
    for (const want of levels) {
      assert.deepEqual(got[file][want.level], want, `${file} level ${want.level}`);
      ++compared;
    }
  }
  assert.ok(compared >= 27, `compared ${compared} level hashes`);
});

test('everyPrefixYieldsExactlyItsCompleteLevels', async () => {
  const report = await page.evaluate(() => window.checks.prefixes());
  assert.ok(report.length >= 7);
  for (const r of report) {
    assert.equal(r.mismatchCount, 0, `${r.file}: ${JSON.stringify(r.mismatches)}`);
    assert.deepEqual(r.pieceErrors, [], r.file);
    assert.equal(r.pieceLevels, r.levels, `${r.file}: levels out of the piecewise decode`);
  }
});

test('invalidStreamsReportTheirTypedError', async () => {
  const report = await page.evaluate(() => window.checks.invalidErrors());
  assert.ok(report.length >= 15);
  for (const r of report) {
    assert.equal(r.got, r.want, `${r.file}: ${r.message}`);
    assert.ok(r.message.length > 0 && !r.message.includes('\n'), `${r.file}: one-line message`);
    // An error in level k's chunk still hands out levels 0..k-1 (error.levels).
    // A known chunk out of order is a "stream:" error naming the chunk expected there: in
    // level k's place (v6-end-chunk-before-levels: an 'E' after the base) levels 0..k-1 are out.
    const inLevel = /^level (\d+) chunk/.exec(r.message) ?? /^stream: .* where the level (\d+) chunk was expected/.exec(r.message);
    if (inLevel) assert.deepEqual(r.levelsBefore, Array.from({ length: +inLevel[1] }, (_, k) => k), r.file);
    else if (/^(header|base) chunk|^stream/.test(r.message)) assert.deepEqual(r.levelsBefore ?? [], [], r.file);
    assert.ok(r.levelsBeforeOk, r.file);
  }
});

test('workerDecodesLikeTheMainThread', async () => {
  const r = await page.evaluate(() => window.checks.workerMatchesMainThread('icosahedron-vnm-3-butterfly-v2.nmsh'));
  assert.deepEqual(r.types, ['header', 'level', 'level', 'level', 'level', 'done']);
  assert.equal(r.same, true);
});

// A model 1e7 from the origin (web/test/far/fandisk-1e7.nmsh: corpus/fandisk.obj moved by
// 1e7 on each axis, made with build/nmenc; hashes.txt from the native decoder): float64
// positions bit-identical to native, and positionsF32() + origin within float32 precision
// of the model's size (2^-24 of its diagonal: float rounding of coordinates relative to a
// point inside the bounding box), where plain float32 coordinates are off by ~1e-1 of it.
test('positionsFarFromTheOriginKeepTheirPrecisionRelativeToTheOrigin', async () => {
  const golden = parseGoldenHashes(readFileSync(new URL('web/test/far/hashes.txt', ROOT), 'utf8')).get('fandisk-1e7.nmsh');
  const r = await page.evaluate(() => window.checks.farFromTheOrigin('/web/test/far/fandisk-1e7.nmsh'));
  for (const levels of [r.whole, r.piecewise]) {
    assert.deepEqual(levels.map(({ level, vertices, triangles, hash }) => ({ level, vertices, triangles, hash })), golden);
    for (const l of levels) {
      assert.ok(l.origin.every((x) => Math.abs(x - 1e7) < 100), `level ${l.level}: origin ${l.origin} near the model`);
      assert.deepEqual(l.origin, levels[0].origin, 'one origin for every level');
      assert.ok(l.relError <= 2 ** -24, `level ${l.level}: positionsF32() + origin off by ${l.relError} of the diagonal`);
      assert.ok(l.plainError > 1e-3, `level ${l.level}: plain float32 off by only ${l.plainError} (not a far-off test)`);
    }
  }
  assert.deepEqual(r.piecewise.map((l) => l.isView), r.piecewise.map(() => true), 'piecewise levels are views');
});

test('decoderWasmAndGlueStayWithin60KBGzipped', (t) => {
  // A page loads one of the two builds: the single-threaded one, or the threaded one with
  // its helper Worker's script.
  for (const files of [['web/dist/nmsh_decoder.wasm', 'web/nmsh.js', 'web/nmsh-worker.js'],
    ['web/dist/nmsh_decoder_mt.wasm', 'web/nmsh.js', 'web/nmsh-worker.js', 'web/nmsh-helper.js']]) {
    const sizes = files.map((f) => gzipSync(readFileSync(new URL(f, ROOT)), { level: 9 }).length);
    const total = sizes.reduce((a, b) => a + b, 0);
    t.diagnostic(`gzipped: ${files.map((f, i) => `${f} ${sizes[i]}`).join(', ')}; total ${total} bytes`);
    assert.ok(total <= 60 * 1024, `${total} bytes gzipped`);
  }
});

// The threaded build in a cross-origin isolated page (web/serve.js sends COOP/COEP), its
// helper Worker running and every level split between the threads in chunks of 4
// elements: the same golden hashes, prefixes, piecewise appends, errors and views.
test('threadedDecoderGivesTheSameLevelsErrorsAndViews', async () => {
  const tp = await b.newPage();
  try {
    await tp.goto(`${b.base}/web/test/harness.html?threads`);
    await tp.waitForFunction(() => window.checksReady === true);
    assert.deepEqual(await tp.evaluate(() => window.checks.threadsInfo()), { isolated: true, threads: 2 });
    const golden = parseGoldenHashes(readFileSync(new URL('corpus/golden/hashes.txt', ROOT), 'utf8'));
    const got = await tp.evaluate(() => window.checks.goldenHashes());
    for (const [file, levels] of golden) assert.deepEqual(got[file], levels, file);
    for (const r of await tp.evaluate(() => window.checks.prefixes())) {
      assert.equal(r.mismatchCount, 0, `${r.file}: ${JSON.stringify(r.mismatches)}`);
      assert.deepEqual(r.pieceErrors, [], r.file);
    }
    const single = await page.evaluate(() => window.checks.invalidErrors());
    const threaded = await tp.evaluate(() => window.checks.invalidErrors());
    assert.deepEqual(threaded, single);
    const v = await tp.evaluate(() => window.checks.viewsSurviveLaterLevelsAndMemoryGrowth('/web/viewer/samples/spot.nmsh'));
    assert.deepEqual(v.whole, v.want);
    assert.equal(v.grew, true, 'the shared memory grew');
    assert.equal(v.lastAfterGrowth, v.want[3]);
    assert.equal(v.f32ok, true);
  } finally {
    await tp.close();
  }
});

test('version6LevelsAfterALongChunkAreCopiedBeforeTheBuffersAreReused', async () => {
  const golden = parseGoldenHashes(readFileSync(new URL('corpus/golden/hashes.txt', ROOT), 'utf8')).get('torus-vvm-4-v6-crc32.nmsh');
  const r = await page.evaluate(() => window.checks.v6LevelsAfterALongChunk());
  assert.deepEqual(r.ends, ['H', 'B', 'X', 'L', 'L', 'L', 'L']);
  assert.deepEqual(r.isView, [false, false, false, false, true]);
  assert.deepEqual(r.levels, golden);
});

test('viewsSurviveLaterLevelsAndMemoryGrowth', async () => {
  const r = await page.evaluate(() => window.checks.viewsSurviveLaterLevelsAndMemoryGrowth('/web/viewer/samples/spot.nmsh'));
  assert.equal(r.want.length, 4);
  assert.deepEqual(r.whole, r.want, 'levels from one append equal those from chunk-by-chunk appends');
  assert.deepEqual(r.isView, [false, false, false, true]);
  assert.equal(r.grew, true, 'WASM memory grew');
  assert.equal(r.lastAfterGrowth, r.want[3]);
  assert.equal(r.f32ok, true);
});
