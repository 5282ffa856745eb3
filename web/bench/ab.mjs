#!/usr/bin/env node
// Two WASM decoder builds against each other in one Node process (run by hand; not a test):
// both modules loaded, decodes alternated A, B, B, A, A, B ... so that a loaded machine
// disturbs both alike; per stream the best and median wall time and the median process CPU time of
// each, and B / A. Each decode as bench.js does it in the page: 64-byte appends, every
// level's positions converted to float32.
//   node web/bench/ab.mjs OLD.wasm NEW.wasm 80 build/web-bench/horse.nmsh build/web-bench/igea.nmsh
// A threaded build (dist/nmsh_decoder_mt.wasm) runs with its helper thread (waited for);
// its CPU time then counts both threads, so compare wall times.
import { readFileSync } from 'node:fs';

const [a, b, reps, ...files] = process.argv.slice(2);
if (!b || !(Number(reps) > 0) || !files.length) {
  console.error('usage: ab.mjs A.wasm B.wasm REPS FILE.nmsh...');
  process.exit(1);
}
const mods = [];
for (const [i, w] of [a, b].entries()) {
  // A second import of nmsh.js under another URL: its own module state, its own instance.
  const m = await import(new URL(`../nmsh.js?build=${i}`, import.meta.url).href);
  await m.initNmsh(readFileSync(w));
  for (let t = 0; t < 200 && m.decoderThreads && m.decoderThreads() < 2 && w.includes('_mt'); ++t)
    await new Promise((r) => setTimeout(r, 10));
  console.log(`${['A', 'B'][i]}: ${w}, ${m.decoderThreads ? m.decoderThreads() : 1} thread(s)`);
  mods.push(m);
}
const median = (x) => x[x.length >> 1];
for (const file of files) {
  const bytes = new Uint8Array(readFileSync(file));
  const wall = [[], []], cpu = [[], []];
  // Rounds alternate A, B and B, A (so neither always runs second, on caches the other
  // warmed or after its garbage); each round's B / A of CPU time is kept: two decodes
  // in a row see nearly the same load, which drifts over seconds on a shared machine.
  const pairRatio = [];
  for (let r = 0; r < Number(reps); ++r) {
    const c = [0, 0];
    for (const i of r % 2 ? [1, 0] : [0, 1]) {
      const dec = new mods[i].NmshDecoder();
      const t0 = performance.now(), c0 = process.cpuUsage();
      for (let pos = 0; pos < bytes.length; pos += 64)
        for (const l of dec.append(bytes.subarray(pos, pos + 64))) l.positionsF32();
      dec.finish();
      wall[i].push(performance.now() - t0);
      const u = process.cpuUsage(c0);
      c[i] = (u.user + u.system) / 1e3;
      cpu[i].push(c[i]);
      dec.dispose();
    }
    pairRatio.push(c[1] / c[0]);
  }
  for (const x of [...wall, ...cpu, pairRatio]) x.sort((p, q) => p - q);
  const q = (x, f) => x[Math.floor(f * (x.length - 1))];
  const f = (x) => `best ${x[0].toFixed(2)} median ${median(x).toFixed(2)} ms`;
  console.log(`${file}: wall A ${f(wall[0])}, B ${f(wall[1])}; CPU median A ${median(cpu[0]).toFixed(2)}, ` +
              `B ${median(cpu[1]).toFixed(2)} ms; B / A: best wall ${(wall[1][0] / wall[0][0]).toFixed(3)}, ` +
              `median CPU ${(median(cpu[1]) / median(cpu[0])).toFixed(3)}, median of the rounds' CPU ratios ` +
              `${median(pairRatio).toFixed(3)} [IQR ${q(pairRatio, 0.25).toFixed(3)}–${q(pairRatio, 0.75).toFixed(3)}]`);
}
