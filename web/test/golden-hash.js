// The golden-file hash of tests/format/test_golden_hash.h, in JS: FNV-1a 64 over the
// positions as little-endian doubles (x, y, z per vertex) then the triangles as
// little-endian uint32 triples. Typed arrays are little-endian on every WASM host, so the
// bytes of the decoder's own Float64Array / Uint32Array are exactly those bytes.
// 64-bit arithmetic on two uint32 halves (BigInt is ~50x slower).
export function fnv1a64(arrays) {
  let hi = 0xcbf29ce4, lo = 0x84222325;
  for (const a of arrays) {
    const bytes = new Uint8Array(a.buffer, a.byteOffset, a.byteLength);
    for (let i = 0; i < bytes.length; ++i) {
      lo = (lo ^ bytes[i]) >>> 0;
      // h * 0x100000001b3 = h * 0x1b3 + (h << 40), mod 2^64
      const a0 = (lo & 0xffff) * 0x1b3;
      const a1 = (lo >>> 16) * 0x1b3 + (a0 >>> 16);
      const newLo = (((a1 & 0xffff) << 16) | (a0 & 0xffff)) >>> 0;
      hi = (Math.imul(hi, 0x1b3) + Math.floor(a1 / 0x10000) + (lo << 8)) >>> 0;
      lo = newLo;
    }
  }
  return hi.toString(16).padStart(8, '0') + lo.toString(16).padStart(8, '0');
}

export function levelHash(level) {
  return fnv1a64([level.positions, level.indices]);
}

// corpus/golden/hashes.txt -> Map(file -> [{level, vertices, triangles, hash}]).
export function parseGoldenHashes(text) {
  const files = new Map();
  for (const line of text.split('\n')) {
    if (!line.trim() || line.startsWith('#')) continue;
    const [file, level, vertices, triangles, hash] = line.trim().split(/\s+/);
    if (!files.has(file)) files.set(file, []);
    files.get(file).push({ level: +level, vertices: +vertices, triangles: +triangles, hash });
  }
  return files;
}
