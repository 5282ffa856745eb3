// nmsh progressive-mesh decoder for browsers, Web Workers and Node: a push-model wrapper
// around the WebAssembly build of format/ (the C++ NmshStreamDecoder). Types: nmsh.d.ts.
//
//   await initNmsh();                       // fetches dist/nmsh_decoder.wasm once
//   const dec = new NmshDecoder();
//   for await (const piece of response.body)
//     for (const lvl of dec.append(piece)) draw(lvl.positionsF32(), lvl.indices);
//   dec.finish();                           // throws if the stream ended early
//   dec.dispose();
//
// Levels returned by append(): the last one's arrays are views into WASM memory, valid
// until the next append/finish/dispose on the same decoder (no copy); any earlier level
// completed by the same call is copied out first, since the decoder reuses its buffers.
// Call level.copy() to keep a level (e.g. to post it from a Worker with transfer lists).

const STATUS_NEED_MORE_DATA = 0, STATUS_HEADER_READY = 1, STATUS_LEVEL_READY = 2, STATUS_FINISHED = 3;

/** The decoder's error codes (format/nmsh_decoder.h, NmshError), index = code. */
export const NMSH_ERRORS = Object.freeze([
  'None', 'BadMagic', 'UnsupportedVersion', 'ChecksumMismatch', 'MalformedField', 'TrailingBytes',
  'LimitExceeded', 'Truncated', 'OutOfMemory', 'InvalidArgument', 'NonFinite',
]);

/** A typed decoding error: `code` is one of NMSH_ERRORS, `message` the decoder's one-line detail. */
export class NmshError extends Error {
  constructor(code, message) {
    super(message);
    this.name = 'NmshError';
    this.code = code;
    /** From append(): the levels that call completed before the error (else empty). */
    this.levels = [];
  }
}

let wasm = null;  // the instance's exports (and its memory) once initNmsh() resolved
let initPromise = null;
let helper = null;  // the threaded build's helper Worker

// Whether this context can run the threaded build: shared memory needs a cross-origin
// isolated page (COOP/COEP headers, web/serve.js) in a browser; Node always has it.
function canShareMemory() {
  if (typeof SharedArrayBuffer === 'undefined') return false;
  if (typeof process !== 'undefined' && process.versions?.node) return true;
  return globalThis.crossOriginIsolated === true && typeof Worker !== 'undefined';
}

/**
 * Loads and instantiates the decoder once. `source`: a URL (default: dist/nmsh_decoder.wasm
 * next to this file, or dist/nmsh_decoder_mt.wasm with threads), a Response, bytes, or a
 * compiled WebAssembly.Module (a threaded one if it imports its memory).
 * options.threads: true loads the threaded build where shared memory is available (a
 * cross-origin isolated page, or Node), with a helper Worker; by default (or elsewhere) the
 * single-threaded one. A threaded module given as `source` starts its helper unless
 * threads is false (then it decodes on one thread). Both builds decode the same bits.
 */
export function initNmsh(source, options = {}) {
  if (!initPromise) initPromise = instantiate(source, options).then((exports) => {
    exports._initialize();  // runs the C++ static constructors (a reactor module)
    wasm = exports;
    if (exports.nmsh_helper_main && options.threads !== false) startHelper(exports);
  }, (e) => {
    initPromise = null;
    throw e;
  });
  return initPromise;
}

/** Decoding threads of the loaded decoder: 2 once its helper Worker runs, else 1. */
export function decoderThreads() { return wasm?.nmsh_threads ? wasm.nmsh_threads() : 1; }

// The helper thread: a second instance of the module on the same memory. Decoders work
// alone until it runs (format/decode_helper.h: it announces itself in shared memory).
async function startHelper(exports) {
  const stackTop = exports.nmsh_helper_stack(256 << 10);
  if (!stackTop) return;
  const url = new URL('./nmsh-helper.js', import.meta.url);
  if (typeof Worker !== 'undefined') {
    helper = new Worker(url, { type: 'module' });
  } else {
    const { Worker: NodeWorker } = await import('node:worker_threads');
    helper = new NodeWorker(url);
    helper.unref();  // a Node process may exit while the helper waits for jobs
  }
  helper.postMessage({ module: exports.module, memory: exports.memory, stackTop });
}

async function instantiate(source, options) {
  // The standalone build imports only these two (and the threaded one its memory): growth
  // is noticed by re-creating views after each call, and an exit means abort (e.g. out of
  // memory), raised as an error.
  const imports = {
    env: { emscripten_notify_memory_growth() {} },
    wasi_snapshot_preview1: { proc_exit(code) { throw new NmshError('OutOfMemory', `decoder aborted (exit ${code})`); } },
  };
  const threaded = (m) => WebAssembly.Module.imports(m).some((i) => i.kind === 'memory');
  const finish = (module, instance) => {
    const ex = { ...instance.exports, module };
    if (imports.env.memory) ex.memory = imports.env.memory;
    return ex;
  };
  const compile = async (src) => {
    if (src instanceof WebAssembly.Module) return src;
    if (typeof Response !== 'undefined' && src instanceof Response) {
      if (!src.ok) throw new Error(`nmsh: cannot load the decoder (${src.status} ${src.url})`);
      if (WebAssembly.compileStreaming && src.headers.get('content-type') === 'application/wasm')
        return WebAssembly.compileStreaming(src);
      src = await src.arrayBuffer();
    }
    return WebAssembly.compile(src);
  };
  if (source === undefined)
    source = new URL(options.threads && canShareMemory() ? './dist/nmsh_decoder_mt.wasm' : './dist/nmsh_decoder.wasm', import.meta.url);
  if (source instanceof URL || typeof source === 'string') {
    const url = String(source);
    if (url.startsWith('file:')) {  // Node: no fetch of file URLs
      const { readFile } = await import('node:fs/promises');
      source = await readFile(new URL(url));
    } else {
      source = await fetch(url);
    }
  }
  const module = await compile(source);
  if (threaded(module)) {
    if (!canShareMemory()) throw new Error('nmsh: the threaded decoder needs shared memory (a cross-origin isolated page)');
    // 4 MB to start (the build's INITIAL_MEMORY), growing to at most 4 GB.
    imports.env.memory = new WebAssembly.Memory({ initial: 64, maximum: 65536, shared: true });
  }
  return finish(module, await WebAssembly.instantiate(module, imports));
}

function cString(ptr) {
  const bytes = new Uint8Array(wasm.memory.buffer, ptr);
  let n = 0;
  while (bytes[n] !== 0) ++n;
  return new TextDecoder().decode(bytes.slice(0, n));  // a copy: TextDecoder rejects shared memory
}

/** One decoded level: the mesh after `level` refinements of the base mesh (level 0). */
class NmshLevel {
  constructor(dec, level, codedBytes, positions, indices, isView, origin) {
    this.level = level;
    this.vertices = positions.length / 3;
    this.triangles = indices.length / 3;
    /** Bytes of the stream that carry levels 0..level: magic, header and their chunks (unknown chunks not counted). */
    this.codedBytes = codedBytes;
    this.isView = isView;
    /** What positionsF32() is relative to: the base mesh's bounding-box centre (x, y, z), the same for every level. */
    this.origin = origin;
    this._dec = dec;
    this._positions = positions;
    this._indices = indices;
    this._f32 = null;
  }

  // Views are re-made if WASM memory grew since (growth detaches the old ArrayBuffer).
  _fresh() {
    if (this.isView && this._positions.buffer !== wasm.memory.buffer) {
      const v = this._dec._view();
      this._positions = v._positions;
      this._indices = v._indices;
    }
  }

  /** x, y, z per vertex, the decoder's own doubles (bit-identical to the native decoder). */
  get positions() { this._fresh(); return this._positions; }

  /** Three vertex indices per triangle. */
  get indices() { this._fresh(); return this._indices; }

  /**
   * Positions minus `origin`, as float32 (for WebGL: draw them with a model translation by
   * `origin`, so a model far from (0, 0, 0) keeps float precision relative to its size); a
   * view into WASM memory when this level is a view. The same floats as the decoder makes.
   */
  positionsF32() {
    if (this._f32) return this._f32;
    if (this.isView) {
      const p = wasm.nmsh_positions_f32(this._dec._ptr);  // may grow memory: read .buffer after
      if (!p && this.vertices) throw new NmshError('OutOfMemory', 'cannot allocate the float32 positions');
      return new Float32Array(wasm.memory.buffer, p, this.vertices * 3);
    }
    const p = this._positions, o = this.origin, f = new Float32Array(p.length);
    for (let i = 0; i < p.length; i += 3) {
      f[i] = p[i] - o[0];  // a double difference rounded to float, as in the decoder
      f[i + 1] = p[i + 1] - o[1];
      f[i + 2] = p[i + 2] - o[2];
    }
    return (this._f32 = f);
  }

  /** A copy that owns its buffers (survives later appends; transferable to another thread). */
  copy() {
    return new NmshLevel(null, this.level, this.codedBytes, this.positions.slice(), this.indices.slice(), false,
                         this.origin.slice());
  }
}

/** Push-model streaming decoder; one stream per object. initNmsh() must have resolved. */
export class NmshDecoder {
  /**
   * options.maxVertices / options.maxLevels: lower the decoder's limits (a stream asking for
   * more fails with LimitExceeded before allocating); options.stopAfterLevel: finish early;
   * options.threadGrain (threaded build): elements per chunk of work shared with the helper
   * thread (default 4096, levels under 4 chunks stay on one thread; small values are for tests).
   */
  constructor(options = {}) {
    if (!wasm) throw new Error('nmsh: call and await initNmsh() before creating a decoder');
    this._ptr = wasm.nmsh_new(options.maxVertices ?? 0, options.maxLevels ?? 0);
    if (!this._ptr) throw new NmshError('OutOfMemory', 'cannot allocate the decoder');
    if (options.stopAfterLevel !== undefined) wasm.nmsh_stop_after_level(this._ptr, options.stopAfterLevel);
    if (options.threadGrain && wasm.nmsh_set_grain) wasm.nmsh_set_grain(this._ptr, options.threadGrain);
    this.bytesReceived = 0;
    this.finished = false;
    this._header = null;
    this._origin = null;
    this._error = null;
    // Chunk frames seen so far (spec "Chunks": type byte; up to version 5 a uint32 LE length,
    // payload, CRC-32; from version 6 a varint length, payload, CRC-16 up to 4,080 payload
    // bytes, else CRC-32), tracked only to know whether the decoder could produce another
    // level before the current one's views are handed out: if so, that level is copied first.
    this._frames = [];           // { type, end } in stream offsets
    this._scan = 5;              // offset of the next frame (after magic and version)
    this._frameHead = new Uint8Array(6);
    this._version = -1;          // the stream's version byte once received
  }

  /**
   * Appends received bytes; returns the levels completed by them, coarsest first. Throws
   * NmshError; levels completed before the error in the same call are in error.levels.
   */
  append(bytes) {
    this._check();
    if (!(bytes instanceof Uint8Array)) bytes = new Uint8Array(bytes.buffer ?? bytes, bytes.byteOffset ?? 0, bytes.byteLength);
    this._trackFrames(bytes);
    this.bytesReceived += bytes.length;
    const levels = [];
    let r = 0;
    if (bytes.length) {
      const dst = this._call(() => wasm.nmsh_input(this._ptr, bytes.length));
      if (!dst) this._fail(8, 'cannot allocate the input buffer');  // OutOfMemory
      new Uint8Array(wasm.memory.buffer, dst, bytes.length).set(bytes);
    }
    r = this._call(() => wasm.nmsh_append(this._ptr, bytes.length));
    for (;;) {
      const status = r & 0xff;
      if (status === STATUS_LEVEL_READY) {
        const level = this._view();
        // Going on may decode the next level into the buffers this view shows: copy it
        // first if a complete chunk (other than End) follows this level's in what we have.
        levels.push(this._moreChunksAfterLevel(level.level) ? level.copy() : level);
      } else if (status === STATUS_HEADER_READY) {
        this._readHeader();
      } else if (status === STATUS_FINISHED) {
        this.finished = true;
        break;
      } else if (status === STATUS_NEED_MORE_DATA) {
        break;
      } else {
        this._fail(r >>> 24, undefined, levels);
      }
      r = this._call(() => wasm.nmsh_append(this._ptr, 0));
    }
    return levels;
  }

  /** Declares the end of the input; throws NmshError (Truncated) unless the stream was complete (End chunk, or version 6's last level). */
  finish() {
    this._check();
    const r = this._call(() => wasm.nmsh_finish(this._ptr));
    if ((r & 0xff) !== STATUS_FINISHED) this._fail(r >>> 24);
    this.finished = true;
  }

  /** Header fields once the header chunk was read, else null. */
  get header() { return this._header; }

  /** The last complete level, -1 before the base mesh. */
  get level() { return this._ptr ? wasm.nmsh_level(this._ptr) : -1; }

  /** positionsF32()'s origin (Float64Array x, y, z: the base mesh's bounding-box centre) once level 0 is decoded, else null. */
  get origin() {
    if (!this._origin && this._ptr && wasm.nmsh_level(this._ptr) >= 0)
      this._origin = Float64Array.from([0, 1, 2], (i) => wasm.nmsh_float_origin(this._ptr, i));
    return this._origin ?? null;
  }

  /** The last complete level as views (valid until the next call on this decoder), or null. */
  current() { return this._ptr && this.level >= 0 ? this._view() : null; }

  codedBytesForLevel(k) {
    if (!this._header || k < 0) return 0;
    let n = this._header.headerBytes;
    for (let i = 0; i <= k; ++i) n += wasm.nmsh_level_field(this._ptr, i, 2);
    return n;
  }

  /** Frees the WASM-side decoder; views it handed out become invalid. */
  dispose() {
    if (this._ptr) wasm.nmsh_free(this._ptr);
    this._ptr = 0;
  }

  _trackFrames(bytes) {
    const start = this.bytesReceived, end = start + bytes.length;
    if (this._version < 0 && start <= 4 && end > 4) this._version = bytes[4 - start];
    if (this._version < 0) return;
    const compact = this._version >= 6;
    for (;;) {
      for (let p = Math.max(this._scan, start); p < Math.min(this._scan + 6, end); ++p) this._frameHead[p - this._scan] = bytes[p - start];
      const h = this._frameHead, have = Math.min(end, this._scan + 6) - this._scan;  // head bytes received
      let len = 0, head = 5;
      if (!compact) {
        if (have < 5) return;
        len = (h[1] | (h[2] << 8) | (h[3] << 16) | (h[4] << 24)) >>> 0;
      } else {
        let i = 0;
        for (; i < 5; ++i) {
          if (1 + i >= have) return;
          len += (h[1 + i] & 0x7f) * 2 ** (7 * i);
          if (!(h[1 + i] & 0x80)) break;
        }
        if (i === 5) return;  // not a valid length: the decoder reports it
        head = 2 + i;
      }
      const size = head + len + (compact && len <= 4080 ? 2 : 4);
      this._frames.push({ type: h[0], end: this._scan + size });
      this._scan += size;
    }
  }

  _moreChunksAfterLevel(k) {
    // The k-th base/level chunk ends where level k's bytes end; unknown frame types count
    // as possible levels (a copy too many is only slower).
    let seen = -1, i = 0;
    for (; i < this._frames.length && seen < k; ++i) if (this._frames[i].type === 0x42 || this._frames[i].type === 0x4c) ++seen;
    if (seen < k) return true;  // frames disagree with the decoder: be safe
    for (; i < this._frames.length; ++i)
      if (this._frames[i].end <= this.bytesReceived && this._frames[i].type !== 0x45) return true;  // 'E'
    return false;
  }

  _view() {
    const p = this._ptr;
    const level = wasm.nmsh_level(p), nv = wasm.nmsh_vertex_count(p), nt = wasm.nmsh_triangle_count(p);
    const buf = wasm.memory.buffer;
    const positions = nv ? new Float64Array(buf, wasm.nmsh_positions(p), 3 * nv) : new Float64Array(0);
    const indices = nt ? new Uint32Array(buf, wasm.nmsh_triangles(p), 3 * nt) : new Uint32Array(0);
    return new NmshLevel(this, level, this.codedBytesForLevel(level), positions, indices, true, this.origin);
  }

  _readHeader() {
    const p = this._ptr, L = wasm.nmsh_level_count(p);
    const levels = [];
    for (let k = 0; k <= L; ++k) levels.push({ vertices: wasm.nmsh_level_field(p, k, 0), triangles: wasm.nmsh_level_field(p, k, 1) });
    this._header = {
      version: wasm.nmsh_version(p),
      levelCount: L,
      levels,
      headerBytes: wasm.nmsh_header_bytes(p),
      sourceVertices: wasm.nmsh_source_vertices(p),
      sourceTriangles: wasm.nmsh_source_triangles(p),
      // Format version 6 no longer carries the source bounding box.
      sourceBBoxMin: wasm.nmsh_version(p) >= 6 ? null : [0, 1, 2].map((i) => wasm.nmsh_source_bbox(p, i)),
      sourceBBoxMax: wasm.nmsh_version(p) >= 6 ? null : [3, 4, 5].map((i) => wasm.nmsh_source_bbox(p, i)),
    };
  }

  _check() {
    if (this._error) throw this._error;
    if (!this._ptr) throw new Error('nmsh: decoder used after dispose()');
  }

  // `levels`: those the failing append completed before the error, carried by the error
  // (error.levels) so that a stream failing in level k still shows levels 0..k-1.
  _fail(code, detail, levels = []) {
    const name = NMSH_ERRORS[code] ?? 'MalformedField';
    const e = new NmshError(name, detail || cString(wasm.nmsh_error_detail(this._ptr)) || cString(wasm.nmsh_error_text(code)));
    this._error = new NmshError(name, e.message);  // what later calls throw: no levels
    e.levels = levels;
    throw e;
  }

  // A trap inside WASM (allocation beyond the 4 GB address space aborts) leaves this decoder
  // unusable: report it as OutOfMemory, like the C++ API, and never touch it again.
  _call(f) {
    try {
      return f();
    } catch (e) {
      if (e instanceof NmshError || e instanceof WebAssembly.RuntimeError) {
        this._ptr = 0;
        this._error = e instanceof NmshError ? e : new NmshError('OutOfMemory', `decoder aborted: ${e.message}`);
        throw this._error;
      }
      throw e;
    }
  }
}

/** Decodes a whole buffer; returns every level, copied (convenience for tests and tools). */
export async function decodeAll(bytes, options) {
  await initNmsh();
  const dec = new NmshDecoder(options);
  try {
    const levels = dec.append(bytes).map((l) => l.copy());
    dec.finish();
    return { header: dec.header, levels };
  } finally {
    dec.dispose();
  }
}
