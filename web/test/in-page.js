// Checks that run inside the browser page (web/test/harness.html), called by
// decoder.test.js through puppeteer. Each returns plain data for Node to assert on.
import { initNmsh, NmshDecoder as Decoder, NmshError, decoderThreads } from '../nmsh.js';
import { levelHash, parseGoldenHashes } from './golden-hash.js';

const GOLDEN = '/corpus/golden/';

// harness.html?threads: the same checks with the threaded build and its helper Worker, every
// level split between the two threads in chunks of 4 elements (format/decode_helper.h).
const THREADS = new URLSearchParams(globalThis.location?.search ?? '').has('threads');
class NmshDecoder extends Decoder {
  constructor(options = {}) { super(THREADS ? { threadGrain: 4, ...options } : options); }
}
let ready = null;
async function init() {
  if (!ready) ready = (async () => {
    await initNmsh(undefined, { threads: THREADS });
    for (let t = 0; THREADS && decoderThreads() < 2 && t < 500; ++t) await new Promise((r) => setTimeout(r, 10));
  })();
  return ready;
}

/** What this page runs: crossOriginIsolated, and the decoder's threads once initialized. */
export async function threadsInfo() {
  await init();
  return { isolated: globalThis.crossOriginIsolated === true, threads: decoderThreads() };
}

async function bytesOf(url) {
  const res = await fetch(url);
  if (!res.ok) throw new Error(`${url}: HTTP ${res.status}`);
  return new Uint8Array(await res.arrayBuffer());
}

export async function goldenFiles() {
  return parseGoldenHashes(await (await fetch(GOLDEN + 'hashes.txt')).text());
}

// Every golden stream, appended whole: level -> {vertices, triangles, hash} computed in JS.
export async function goldenHashes() {
  await init();
  const out = {};
  for (const file of (await goldenFiles()).keys()) {
    const dec = new NmshDecoder();
    const levels = dec.append(await bytesOf(GOLDEN + file));
    dec.finish();
    out[file] = levels.map((l) => ({ level: l.level, vertices: l.vertices, triangles: l.triangles, hash: levelHash(l) }));
    dec.dispose();
  }
  return out;
}

// Chunk frames (spec section 4: 4-byte magic, version byte, then per chunk the type; up to
// version 5 a uint32 LE length, the payload and a CRC-32; from version 6 a varint length,
// the payload and a CRC-16 for payloads up to 4,080 bytes, else a CRC-32): the stream
// offset where each chunk ends, read independently of the decoder.
export function chunkEnds(b) {
  const ends = [];
  const compact = b[4] >= 6;
  for (let pos = 5; pos < b.length;) {
    let len = 0, head = 5;
    if (compact) {
      let i = 0;
      for (; i < 5 && pos + 1 + i < b.length; ++i) {
        len += (b[pos + 1 + i] & 0x7f) * 2 ** (7 * i);
        if (!(b[pos + 1 + i] & 0x80)) break;
      }
      if (i === 5 || pos + 1 + i >= b.length) break;
      head = 2 + i;
    } else {
      if (pos + 9 > b.length) break;
      len = (b[pos + 1] | (b[pos + 2] << 8) | (b[pos + 3] << 16) | (b[pos + 4] << 24)) >>> 0;
    }
    const type = String.fromCharCode(b[pos]);
    pos += head + len + (compact && len <= 4080 ? 2 : 4);
    ends.push({ type, end: pos });
  }
  return ends;
}

// For every prefix length n of every golden stream: the levels a fresh decoder returns
// for those n bytes (with their hashes), what the chunk frames say should be complete,
// and what finish() reports. Also the whole stream fed in pieces of 1..7 bytes.
export async function prefixes() {
  await init();
  const report = [];
  const golden = await goldenFiles();
  for (const [file, expected] of golden) {
    const b = await bytesOf(GOLDEN + file);
    const ends = chunkEnds(b);
    const mismatches = [];
    for (let n = 0; n <= b.length; ++n) {
      const complete = ends.filter((c) => c.end <= n && (c.type === 'B' || c.type === 'L')).length;
      const dec = new NmshDecoder();
      const levels = dec.append(b.slice(0, n));
      const got = levels.map((l) => l.level).join(',');
      const want = Array.from({ length: complete }, (_, k) => k).join(',');
      const hashesOk = levels.every((l) => levelHash(l) === expected[l.level].hash);
      let finishError = 'None';
      try { dec.finish(); } catch (e) { finishError = e.code; }
      const finishWant = n === b.length ? 'None' : 'Truncated';
      if (got !== want || !hashesOk || finishError !== finishWant)
        mismatches.push({ n, got, want, hashesOk, finishError, finishWant });
      dec.dispose();
    }
    // Pieces: each level must come out of the append that delivered its chunk's last byte.
    const dec = new NmshDecoder();
    const levelEnds = ends.filter((c) => c.type === 'B' || c.type === 'L').map((c) => c.end);
    // codedBytes: magic, version and header chunk plus the base and level chunks so far.
    const framed = [];
    for (let i = 0, sum = 5; i < ends.length; ++i) {
      const size = ends[i].end - (i ? ends[i - 1].end : 5);
      if ('HBL'.includes(ends[i].type)) sum += size;
      if ('BL'.includes(ends[i].type)) framed.push(sum);
    }
    const pieceErrors = [];
    let pos = 0, seen = 0;
    for (let i = 0; pos < b.length; ++i) {
      const next = Math.min(b.length, pos + 1 + (i % 7));
      for (const l of dec.append(b.subarray(pos, next))) {
        if (!(levelEnds[l.level] > pos && levelEnds[l.level] <= next)) pieceErrors.push(`level ${l.level} out of piece ${pos}..${next}`);
        if (levelHash(l) !== expected[l.level].hash) pieceErrors.push(`level ${l.level} hash`);
        if (l.codedBytes !== framed[l.level]) pieceErrors.push(`level ${l.level} codedBytes ${l.codedBytes}`);
        ++seen;
      }
      pos = next;
    }
    dec.finish();
    dec.dispose();
    report.push({ file, size: b.length, levels: expected.length, mismatches: mismatches.slice(0, 5),
                  mismatchCount: mismatches.length, pieceErrors, pieceLevels: seen });
  }
  return report;
}

function crc32(bytes) {
  let c = ~0;
  for (const b of bytes) {
    c ^= b;
    for (let k = 0; k < 8; ++k) c = (c >>> 1) ^ (0xEDB88320 & -(c & 1));
  }
  return ~c >>> 0;
}

// A version 1 stream with every level's quantization steps set to 1e308 (header rewritten,
// CRC recomputed): level 1's positions overflow, so the decoder must say NonFinite after
// handing out the base mesh (as tests/format/test_hostile_header.cpp does natively).
// Header payload (spec "Header chunk"): flags, level count, five varints, six float32,
// then per level float64 step, float64 tangent step, modes byte.
export function withHugeSteps(stream) {
  const b = stream.slice(), head = 5, payload = head + 5;
  const stored = new DataView(b.buffer).getUint32(payload + b[head + 1] + (b[head + 2] << 8), true);
  if (b[4] !== 1 || crc32(b.subarray(head, payload + b[head + 1] + (b[head + 2] << 8))) !== stored)
    throw new Error('withHugeSteps: not a version 1 stream with a short header chunk');
  const levels = b[payload + 1];
  let pos = payload + 2;
  for (let v = 0; v < 5; ++v) while (b[pos++] & 0x80);
  pos += 24;
  const dv = new DataView(b.buffer);
  for (let l = 0; l < levels; ++l, pos += 17) dv.setFloat64(pos, 1e308, true), dv.setFloat64(pos + 8, 1e308, true);
  const end = payload + b[head + 1] + (b[head + 2] << 8);
  dv.setUint32(end, crc32(b.subarray(head, end)), true);
  return b;
}

// Each invalid golden file (and withHugeSteps of a golden one): the error code the decoder
// reports (append or finish).
export async function invalidErrors() {
  await init();
  const text = await (await fetch(GOLDEN + 'invalid/expected.txt')).text();
  const out = [];
  const made = { 'non-finite (icosahedron-vnm-3.nmsh, steps 1e308)': withHugeSteps(await bytesOf(GOLDEN + 'icosahedron-vnm-3.nmsh')) };
  for (const line of [...text.split('\n'), ...Object.keys(made).map((name) => `${name}\tNonFinite`)]) {
    if (!line.trim() || line.startsWith('#')) continue;
    const [file, want] = line.includes('\t') ? line.split('\t') : line.trim().split(/\s+/);
    const dec = new NmshDecoder();
    let got = 'None', message = '', levelsBefore = null, levelsBeforeOk = true;
    const check = (levels) => {
      // Levels handed out before the error: from append() or carried by the error; each a
      // complete mesh (indices within range).
      levelsBefore = levels.map((l) => l.level);
      levelsBeforeOk = levels.every((l) => l.positions.length === 3 * l.vertices && l.indices.every((i) => i < l.vertices));
    };
    try {
      check(dec.append(made[file] ?? await bytesOf(GOLDEN + 'invalid/' + file)).map((l) => l.copy()));
      dec.finish();
    } catch (e) {
      got = e instanceof NmshError ? e.code : `not an NmshError: ${e}`;
      message = e.message;
      if (e.levels?.length || levelsBefore === null) check(e.levels ?? []);
      // Sticky: the next call throws the same error.
      try { dec.append(new Uint8Array(1)); got += '/not sticky'; } catch (e2) { if (e2.code !== e.code) got += '/not sticky'; }
    }
    dec.dispose();
    out.push({ file, want, got, message, levelsBefore, levelsBeforeOk });
  }
  return out;
}

// The worker (nmsh-worker.js) fed a golden stream in 13-byte pieces: its float32
// positions and indices must equal the main-thread decode's minus the origin, rounded to
// float, and its origins the main thread's.
export async function workerMatchesMainThread(file) {
  await init();
  const b = await bytesOf(GOLDEN + file);
  const dec = new NmshDecoder();
  const ref = dec.append(b).map((l) => l.copy());
  dec.dispose();
  const worker = new Worker(new URL('../nmsh-worker.js', import.meta.url), { type: 'module' });
  const replies = [];
  const done = new Promise((ok) => {
    worker.onmessage = (ev) => { replies.push(ev.data); if (ev.data.type === 'done' || ev.data.type === 'error') ok(); };
  });
  for (let pos = 0, id = 0; pos < b.length; pos += 13) worker.postMessage({ type: 'chunk', id: id++, bytes: b.slice(pos, pos + 13) });
  worker.postMessage({ type: 'end' });
  await done;
  worker.terminate();
  const levels = replies.filter((r) => r.type === 'level');
  const same = levels.length === ref.length && levels.every((l, k) =>
    l.level === k && l.indices.length === ref[k].indices.length && l.indices.every((v, i) => v === ref[k].indices[i]) &&
    l.origin.every((x, d) => x === ref[k].origin[d]) && l.positions.length === ref[k].positions.length &&
    l.positions.every((v, i) => v === Math.fround(ref[k].positions[i] - ref[k].origin[i % 3])));
  return { types: replies.map((r) => r.type), levels: levels.length, same };
}

// Views and copies: a stream appended whole hands out several levels from one call (all
// but the last copied before the decoder reuses its buffers); then WASM memory grows (another
// decoder gets a 64 MB input) and the last level's view must still show the same mesh.
export async function viewsSurviveLaterLevelsAndMemoryGrowth(url) {
  await init();
  const b = await bytesOf(url);
  const ends = chunkEnds(b).map((c) => c.end);
  const ref = new NmshDecoder(), want = [];
  for (let pos = 0, i = 0; i < ends.length; pos = ends[i++])
    for (const l of ref.append(b.subarray(pos, ends[i]))) want.push(levelHash(l));
  ref.finish();
  ref.dispose();
  const dec = new NmshDecoder();
  const levels = dec.append(b);
  const whole = levels.map(levelHash);
  const last = levels.at(-1);
  const before = last.positions.buffer.byteLength;
  const other = new NmshDecoder();
  try { other.append(new Uint8Array(64 << 20)); } catch { /* BadMagic: only the input buffer mattered */ }
  other.dispose();
  const after = last.positions.buffer.byteLength;
  const f32 = last.positionsF32();
  const o = last.origin;
  const f32ok = f32.length === last.positions.length && f32.every((v, i) => v === Math.fround(last.positions[i] - o[i % 3])) &&
    levels.every((l) => l.origin.every((x, d) => x === o[d])) && dec.origin.every((x, d) => x === o[d]);
  const r = { want, whole, isView: levels.map((l) => l.isView), grew: after > before, lastAfterGrowth: levelHash(last), f32ok };
  dec.dispose();
  return r;
}

// Version 6 frames after a long chunk: torus-vvm-4-v6-crc32.nmsh with an unknown chunk of
// 5,000 payload bytes (2-byte varint length, CRC-32: spec section 4) after its base chunk,
// appended whole. nmsh.js's frame tracker must find every chunk after the long one to copy
// levels 0..3 before the decoder reuses their buffers; a tracker that took a 2-byte check
// there would misplace the rest, hand out views and the earlier levels would change.
export async function v6LevelsAfterALongChunk() {
  await init();
  const g = await bytesOf(GOLDEN + 'torus-vvm-4-v6-crc32.nmsh');
  const at = chunkEnds(g)[1].end;  // after the base chunk
  const n = 5000;
  const x = new Uint8Array(1 + 2 + n + 4);
  x[0] = 0x58;  // 'X': unknown, skipped
  x[1] = (n & 0x7f) | 0x80;
  x[2] = n >> 7;
  for (let i = 0; i < n; ++i) x[3 + i] = (i * 7 + 3) & 0xff;
  new DataView(x.buffer).setUint32(3 + n, crc32(x.subarray(0, 3 + n)), true);
  const b = new Uint8Array(g.length + x.length);
  b.set(g.subarray(0, at));
  b.set(x, at);
  b.set(g.subarray(at), at + x.length);
  const dec = new NmshDecoder();
  const levels = dec.append(b);
  const r = { ends: chunkEnds(b).map((c) => c.type), isView: levels.map((l) => l.isView), levels: [] };
  // Hash only now, after the whole append: a level that was a view of reused buffers shows the last level's data.
  r.levels = levels.map((l) => ({ level: l.level, vertices: l.vertices, triangles: l.triangles, hash: levelHash(l) }));
  dec.finish();
  dec.dispose();
  return r;
}

// A stream of a model 1e7 away from the origin (web/test/far/): for every level, the level
// hash (float64 positions, bit-identical to the native decoder's hashes.txt), its origin,
// and the largest error of positionsF32() + origin against those float64 positions, and of
// plain float32 positions (what the API handed out before it had an origin), over the
// level's bounding-box diagonal. Also the views of a piecewise decode (64-byte appends).
export async function farFromTheOrigin(url) {
  await init();
  const b = await bytesOf(url);
  const out = [];
  const measure = (l) => {
    const p = l.positions, f = l.positionsF32(), o = l.origin;
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < p.length; ++i) { lo[i % 3] = Math.min(lo[i % 3], p[i]); hi[i % 3] = Math.max(hi[i % 3], p[i]); }
    const diag = Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    let rel = 0, plain = 0;
    for (let i = 0; i < p.length; ++i) {
      rel = Math.max(rel, Math.abs(f[i] + o[i % 3] - p[i]));
      plain = Math.max(plain, Math.abs(Math.fround(p[i]) - p[i]));
    }
    return { level: l.level, vertices: l.vertices, triangles: l.triangles, hash: levelHash(l), origin: Array.from(o),
             relError: rel / diag, plainError: plain / diag, isView: l.isView };
  };
  const whole = new NmshDecoder();
  for (const l of whole.append(b)) out.push(measure(l));
  whole.finish();
  whole.dispose();
  const pieces = new NmshDecoder(), piecewise = [];
  for (let pos = 0; pos < b.length; pos += 64) for (const l of pieces.append(b.subarray(pos, pos + 64))) piecewise.push(measure(l));
  pieces.finish();
  pieces.dispose();
  return { whole: out, piecewise };
}
