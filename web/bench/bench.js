// Decode throughput in the page (run by bench/run.js): the nmsh WASM decoder on a whole
// .nmsh (every level, as a progressive viewer gets them, positions converted to float32
// for WebGL) against draco3d's WASM decoder on a .drc (decode plus the copy of indices and
// float32 positions out of its heap, as three.js's DRACOLoader does). Bytes are in memory
// before timing: this measures decoding, not the network.
import * as single from '../nmsh.js';

// The threaded build (a cross-origin isolated page: web/serve.js sends COOP/COEP) as a
// second copy of nmsh.js, so both builds run in this page: its own module state.
let threaded = null;
export async function threadedDecoder() {
  if (!threaded) {
    const m = await import('../nmsh.js?threads');
    await m.initNmsh(undefined, { threads: true });
    for (let t = 0; m.decoderThreads() < 2 && t < 500; ++t) await new Promise((r) => setTimeout(r, 10));
    threaded = m;
  }
  return { threads: threaded.decoderThreads(), isolated: globalThis.crossOriginIsolated === true };
}

async function bytesOf(url) {
  const res = await fetch(url);
  if (!res.ok) throw new Error(`${url}: HTTP ${res.status}`);
  return new Uint8Array(await res.arrayBuffer());
}

// One decode of the whole stream, fed in `piece`-byte appends so the time at which each
// level comes out is known (to within one piece's decode).
function nmshOnce(bytes, piece, api) {
  const dec = new api.NmshDecoder();
  const t0 = performance.now();
  const levels = [];
  for (let pos = 0; pos < bytes.length; pos += piece)
    for (const l of dec.append(bytes.subarray(pos, pos + piece))) {
      l.positionsF32();
      levels.push({ level: l.level, triangles: l.triangles, vertices: l.vertices, ms: performance.now() - t0 });
    }
  dec.finish();
  const ms = performance.now() - t0;
  dec.dispose();
  return { ms, first: levels[0].ms, final: levels.at(-1).ms, triangles: levels.at(-1).triangles, vertices: levels.at(-1).vertices, levels };
}

let dracoModule = null;

function dracoOnce(draco, bytes) {
  const t0 = performance.now();
  const decoder = new draco.Decoder(), mesh = new draco.Mesh();
  const status = decoder.DecodeArrayToMesh(bytes, bytes.length, mesh);
  if (!status.ok()) throw new Error(`draco: ${status.error_msg()}`);
  const nf = mesh.num_faces(), np = mesh.num_points();
  const ib = nf * 3 * 4, ip = draco._malloc(ib);
  decoder.GetTrianglesUInt32Array(mesh, ib, ip);
  const indices = new Uint32Array(draco.HEAPU32.buffer, ip, nf * 3).slice();
  draco._free(ip);
  const attr = decoder.GetAttribute(mesh, decoder.GetAttributeId(mesh, draco.POSITION));
  const pb = np * 3 * 4, pp = draco._malloc(pb);
  decoder.GetAttributeDataArrayForAllPoints(mesh, attr, draco.DT_FLOAT32, pb, pp);
  const positions = new Float32Array(draco.HEAPF32.buffer, pp, np * 3).slice();
  draco._free(pp);
  draco.destroy(mesh);
  draco.destroy(decoder);
  const ms = performance.now() - t0;
  return { ms, first: ms, final: ms, triangles: indices.length / 3, vertices: positions.length / 3 };
}

// The three decoders in turns (single-threaded nmsh, threaded nmsh, draco3d), so that a
// machine whose load changes by the second slows all three alike: what the ratio needs.
// `warmup` rounds first (untimed: WASM tier-up to optimized code, JIT, memory growth), then
// `reps` timed rounds; each round decodes each once, in an order that rotates from round to
// round (no decoder always runs right after another). Returns every timed decode in round
// order (run.js takes medians, spreads and per-round ratios) and one full level record.
export async function inTurns(nmshUrl, drcUrl, reps = 31, warmup = 8) {
  await single.initNmsh();
  await threadedDecoder();
  if (!dracoModule) {
    const wasmBinary = await bytesOf('/web/node_modules/draco3d/draco_decoder.wasm');
    dracoModule = await window.DracoDecoderModule({ wasmBinary });
  }
  const nb = await bytesOf(nmshUrl), db = await bytesOf(drcUrl);
  const decoders = [
    ['single', () => nmshOnce(nb, 64, single)],
    ['threaded', () => nmshOnce(nb, 64, threaded)],
    ['draco', () => dracoOnce(dracoModule, db)],
  ];
  const runs = { single: [], threaded: [], draco: [] };
  for (let i = 0; i < warmup + reps; ++i)
    for (let j = 0; j < decoders.length; ++j) {
      const [name, once] = decoders[(i + j) % decoders.length];
      const r = once();
      if (i >= warmup) runs[name].push(r);
    }
  const out = {};
  for (const [k, r] of Object.entries(runs)) {
    const byTime = [...r].sort((a, b) => a.ms - b.ms);
    out[k] = { bytes: k === 'draco' ? db.length : nb.length, triangles: r[0].triangles, ms: r.map((x) => x.ms),
               first: r.map((x) => x.first), median: byTime[byTime.length >> 1] };
  }
  return out;
}
