#!/usr/bin/env node
// Browser decode benchmark (run by hand: scripts/web.sh --bench). Decodes the horse and
// igea streams made by make-streams.sh (build/web-bench/) with the nmsh WASM decoder and
// the same meshes at about the same PSNR with draco3d's WASM decoder, in one headless
// chromium run (the nmsh decoder both single-threaded and threaded), then loads each .nmsh into the viewer through a throttled server to time
// "first level on screen after its bytes arrived". Prints the issue's summary line last.
import { readFileSync } from 'node:fs';
import { launch } from '../test/browser.js';

const dir = process.env.NMSH_BENCH_DIR ?? 'build/web-bench';
const meshes = JSON.parse(readFileSync(`${dir}/streams.json`, 'utf8'));
const median = (a) => [...a].sort((x, y) => x - y)[a.length >> 1];
const b = await launch();
try {
  const page = await b.newPage();
  await page.goto(`${b.base}/web/bench/bench.html`);
  await page.waitForFunction(() => window.benchReady === true);
  // Both nmsh builds (web/nmsh.js: single-threaded, and threaded with its helper Worker in
  // this cross-origin isolated page) and draco3d, one decode of each in turn (bench.js
  // inTurns), best of NMSH_BENCH_REPS (15) each.
  const reps = Number(process.env.NMSH_BENCH_REPS ?? 15);  // decodes per decoder and mesh (best and median)
  const info = await page.evaluate(() => window.bench.threadedDecoder());
  console.log(`page: cross-origin isolated ${info.isolated}, threaded decoder ${info.threads} thread(s)`);
  const total = { nmsh: { tri: 0, ms: 0 }, nmsh1: { tri: 0, ms: 0 }, draco: { tri: 0, ms: 0 } };
  for (const m of meshes) {
    const all = await page.evaluate((u, v, r) => window.bench.inTurns(u, v, r), `/${dir}/${m.nmsh}`, `/${dir}/${m.drc}`, reps);
    const n1 = all.single, n = all.threaded, d = all.draco;
    const dt = d.best.triangles / d.best.ms / 1e3;
    for (const [label, r] of [['nmsh, 1 thread', n1], [`nmsh, ${info.threads} threads`, n]]) {
      const t = r.best.triangles / r.best.ms / 1e3;
      console.log(`${m.name}: ${label}: ${r.bytes} B (${m.nmshPsnr.toFixed(1)} dB), ${r.best.triangles} triangles, ` +
        `first level ${r.best.first.toFixed(2)} ms, final level ${r.best.final.toFixed(1)} ms (median ${r.median.final.toFixed(1)}), ${t.toFixed(1)} M triangles/s; ratio ${(t / dt).toFixed(1)}`);
      console.log(`${m.name}: ${label}: levels ${r.best.levels.map((l) => `${l.level}:${l.triangles}@${l.ms.toFixed(1)}ms`).join(' ')}`);
    }
    console.log(`${m.name}: draco3d qp ${m.qp} ${d.bytes} B (${m.dracoPsnr.toFixed(1)} dB), ${d.best.triangles} triangles, ` +
      `decode ${d.best.ms.toFixed(1)} ms (median ${d.median.ms.toFixed(1)}), ${dt.toFixed(1)} M triangles/s`);
    total.nmsh.tri += n.best.triangles; total.nmsh.ms += n.best.ms;
    total.nmsh1.tri += n1.best.triangles; total.nmsh1.ms += n1.best.ms;
    total.draco.tri += d.best.triangles; total.draco.ms += d.best.ms;
  }
  // The viewer on a stream arriving in 512-byte pieces every 20 ms (decoder loaded first).
  for (const m of meshes) {
    await page.goto(`${b.base}/web/viewer/?src=`);
    await page.evaluate(() => window.nmshViewer.ready);
    await page.evaluate((u) => { window.nmshViewer.load(u); }, `/${dir}/${m.nmsh}?chunk=512&delay=20`);
    await page.waitForFunction(() => window.nmshViewer.done && window.nmshViewer.levels.every((l) => l.drawnAt !== null), { timeout: 120000 });
    const levels = await page.evaluate(() => window.nmshViewer.levels);
    console.log(`${m.name}: viewer, after the level's last byte arrived: ` +
      levels.map((l) => `level ${l.level} decoded ${(l.decodedAt - l.arrivedAt).toFixed(1)} / on screen ${(l.drawnAt - l.arrivedAt).toFixed(1)} ms`).join(', '));
  }
  // First level on screen, over many loads: `warm` as above (decoder loaded, then the
  // stream), `cold` a fresh page whose stream starts arriving while its worker and WASM
  // are still starting. Times from the arrival of level 0's last byte.
  const loads = Number(process.env.NMSH_BENCH_LOADS ?? 10);
  for (const m of loads > 0 ? meshes : []) {  // NMSH_BENCH_LOADS=0: decode throughput only
    const url = `/${dir}/${m.nmsh}?chunk=512&delay=20`;
    for (const mode of ['warm', 'cold']) {
      const decoded = [], shown = [];
      for (let i = 0; i < loads; ++i) {
        if (mode === 'warm') {
          await page.goto(`${b.base}/web/viewer/?src=`);
          await page.evaluate(() => window.nmshViewer.ready);
          await page.evaluate((u) => { window.nmshViewer.load(u); }, url);
        } else {
          await page.goto(`${b.base}/web/viewer/?src=${encodeURIComponent(url)}`);
        }
        await page.waitForFunction(() => window.nmshViewer.levels[0]?.drawnAt != null, { timeout: 120000 });
        const l0 = await page.evaluate(() => window.nmshViewer.levels[0]);
        decoded.push(l0.decodedAt - l0.arrivedAt);
        shown.push(l0.drawnAt - l0.arrivedAt);
      }
      const ms = (a) => a.map((x) => x.toFixed(0)).join(' ');
      console.log(`${m.name}: first level, ${mode} page, ${loads} loads: on screen within 50 ms in ` +
        `${shown.filter((x) => x <= 50).length} of ${loads}, median ${median(shown).toFixed(1)} ms, max ` +
        `${Math.max(...shown).toFixed(1)} ms (decoded after ${ms(decoded)}; on screen after ${ms(shown)} ms)`);
    }
  }
  const nm = total.nmsh.tri / total.nmsh.ms / 1e3, dm = total.draco.tri / total.draco.ms / 1e3;
  const n1 = total.nmsh1.tri / total.nmsh1.ms / 1e3;
  console.log(`single-threaded build: nmsh ${n1.toFixed(1)} M triangles/s, draco3d ${dm.toFixed(1)} M triangles/s (ratio ${(n1 / dm).toFixed(1)})`);
  console.log(`browser decode: nmsh ${nm.toFixed(1)} M triangles/s, draco3d ${dm.toFixed(1)} M triangles/s (ratio ${(nm / dm).toFixed(1)})`);
} finally {
  await b.close();
}
