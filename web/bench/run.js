#!/usr/bin/env node
// Browser decode benchmark (run by hand: scripts/web.sh --bench). Decodes the horse and
// igea streams made by make-streams.sh (build/web-bench/) with the nmsh WASM decoder and
// the same meshes at about the same PSNR with draco3d's WASM decoder, in one headless
// chromium run (the nmsh decoder both single-threaded and threaded; medians of interleaved
// rounds after a warm-up), then loads each .nmsh into the viewer through a throttled server
// to time "first level on screen after its bytes arrived". Prints the issue's summary line
// last: the single-threaded build against draco3d (both on one thread).
import { readFileSync } from 'node:fs';
import { launch } from '../test/browser.js';

const dir = process.env.NMSH_BENCH_DIR ?? 'build/web-bench';
const meshes = JSON.parse(readFileSync(`${dir}/streams.json`, 'utf8'));
const sorted = (a) => [...a].sort((x, y) => x - y);
const median = (a) => sorted(a)[a.length >> 1];
// "[p25–p75, min–max]": the interquartile range and the extremes.
const spread = (a) => {
  const s = sorted(a), q = (f) => s[Math.min(s.length - 1, Math.round(f * (s.length - 1)))], f = (x) => x.toFixed(x < 10 ? 2 : 1);
  return `[IQR ${f(q(0.25))}–${f(q(0.75))}, range ${f(s[0])}–${f(s.at(-1))}]`;
};
const b = await launch();
try {
  const page = await b.newPage();
  await page.goto(`${b.base}/web/bench/bench.html`);
  await page.waitForFunction(() => window.benchReady === true);
  // Both nmsh builds (web/nmsh.js: single-threaded, and threaded with its helper Worker in
  // this cross-origin isolated page) and draco3d: NMSH_BENCH_WARMUP (8) untimed rounds, then
  // NMSH_BENCH_REPS (31) timed rounds of one decode each, in rotating order (bench.js
  // inTurns). Each decoder's figure is its median time; the spread is the interquartile range
  // of the per-round ratios (nmsh's time over draco3d's time of the same round).
  const reps = Number(process.env.NMSH_BENCH_REPS ?? 31), warmup = Number(process.env.NMSH_BENCH_WARMUP ?? 8);
  const info = await page.evaluate(() => window.bench.threadedDecoder());
  console.log(`page: cross-origin isolated ${info.isolated}, threaded decoder ${info.threads} thread(s); ` +
    `${warmup} warm-up rounds, then ${reps} timed rounds per mesh, medians`);
  const total = { single: { tri: 0, ms: 0 }, threaded: { tri: 0, ms: 0 }, draco: { tri: 0, ms: 0 } };
  const perRound = { single: [], threaded: [] };  // per-round ratios, both meshes' times summed
  for (const m of meshes) {
    const all = await page.evaluate((u, v, r, w) => window.bench.inTurns(u, v, r, w), `/${dir}/${m.nmsh}`, `/${dir}/${m.drc}`, reps, warmup);
    const d = all.draco, dm = median(d.ms), dt = d.triangles / dm / 1e3;
    for (const [key, label] of [['single', 'nmsh, 1 thread'], ['threaded', `nmsh, ${info.threads} threads`]]) {
      const r = all[key], ms = median(r.ms), t = r.triangles / ms / 1e3;
      const ratios = r.ms.map((x, i) => (r.triangles / x) / (d.triangles / d.ms[i]));
      console.log(`${m.name}: ${label}: ${r.bytes} B (${m.nmshPsnr.toFixed(1)} dB), ${r.triangles} triangles, ` +
        `first level ${median(r.first).toFixed(2)} ms, final level ${ms.toFixed(1)} ms ${spread(r.ms)}, ` +
        `${t.toFixed(1)} M triangles/s; ratio ${(t / dt).toFixed(1)} (per round ${spread(ratios)})`);
      console.log(`${m.name}: ${label}: levels of the median decode ${r.median.levels.map((l) => `${l.level}:${l.triangles}@${l.ms.toFixed(1)}ms`).join(' ')}`);
      total[key].tri += r.triangles; total[key].ms += ms;
      perRound[key].push(r.ms.map((x, i) => ({ n: x, d: d.ms[i], nt: r.triangles, dt: d.triangles })));
    }
    console.log(`${m.name}: draco3d qp ${m.qp} ${d.bytes} B (${m.dracoPsnr.toFixed(1)} dB), ${d.triangles} triangles, ` +
      `decode ${dm.toFixed(1)} ms ${spread(d.ms)}, ${dt.toFixed(1)} M triangles/s`);
    total.draco.tri += d.triangles; total.draco.ms += dm;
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
  // Triangles/s over both meshes: their triangles over the sum of their median times. The
  // per-round figure: the same with round i's times of both meshes (the spread of the ratio).
  const rate = (k) => total[k].tri / total[k].ms / 1e3;
  const roundRatios = (k) => perRound[k][0].map((_, i) => {
    const rs = perRound[k].map((mesh) => mesh[i]);
    const n = rs.reduce((s, x) => s + x.nt, 0) / rs.reduce((s, x) => s + x.n, 0);
    const d = rs.reduce((s, x) => s + x.dt, 0) / rs.reduce((s, x) => s + x.d, 0);
    return n / d;
  });
  const dr = rate('draco');
  console.log(`threaded build (${info.threads} threads): nmsh ${rate('threaded').toFixed(1)} M triangles/s, draco3d ${dr.toFixed(1)} M triangles/s ` +
    `(ratio ${(rate('threaded') / dr).toFixed(1)}; per round ${spread(roundRatios('threaded'))})`);
  // The meshes differ (nmsh's final level is a remesh, draco3d's the input), so also the
  // time to the whole mesh at equal PSNR, which does not count triangles.
  console.log(`time to the final level at ~70 dB, both meshes (medians summed): nmsh ${total.single.ms.toFixed(1)} ms, ` +
    `draco3d ${total.draco.ms.toFixed(1)} ms (draco3d / nmsh ${(total.draco.ms / total.single.ms).toFixed(1)})`);
  console.log(`ratio spread (single-threaded build, per round of ${meshes.length} meshes, ${reps} rounds): ${spread(roundRatios('single'))}`);
  console.log(`browser decode: nmsh ${rate('single').toFixed(1)} M triangles/s, draco3d ${dr.toFixed(1)} M triangles/s (ratio ${(rate('single') / dr).toFixed(1)})`);
} finally {
  await b.close();
}
