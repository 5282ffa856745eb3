#!/usr/bin/env node
// WASM decode timing in Node (V8, chromium's engine), to compare two decoder builds within
// one run (run by hand; not a test): best of REPS decodes per file, fed in 64-byte appends
// with every level's positions converted to float32, as bench.js does in the page.
//   node web/bench/wasm-decode.mjs web/dist/nmsh_decoder.wasm 15 build/web-bench/horse.nmsh build/web-bench/igea.nmsh
// NMSH_PIECE=N appends N bytes at a time instead; NMSH_NO_F32=1 skips the float32 conversion
// (to see what the JS side of the benchmark costs).
import { readFileSync } from 'node:fs';
import { initNmsh, NmshDecoder } from '../nmsh.js';
import { levelHash } from '../test/golden-hash.js';

const [wasmPath, reps, ...files] = process.argv.slice(2);
const piece = Number(process.env.NMSH_PIECE ?? 64), f32 = !process.env.NMSH_NO_F32;
await initNmsh(readFileSync(wasmPath));
for (const file of files) {
  const bytes = new Uint8Array(readFileSync(file));
  let best = Infinity, last = null, hash = '';
  for (let r = 0; r < Number(reps); ++r) {
    const dec = new NmshDecoder();
    const t0 = performance.now();
    for (let pos = 0; pos < bytes.length; pos += piece)
      for (const l of dec.append(bytes.subarray(pos, pos + piece))) {
        if (f32) l.positionsF32();
        last = l;
      }
    dec.finish();
    best = Math.min(best, performance.now() - t0);
    if (r === 0) hash = levelHash(last);
    dec.dispose();
  }
  console.log(`${file}: ${last.triangles} triangles, best ${best.toFixed(2)} ms, ` +
              `${(last.triangles / best / 1e3).toFixed(1)} M triangles/s, final level ${hash}`);
}
