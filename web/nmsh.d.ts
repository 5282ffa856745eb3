// Types of nmsh.js: the push-model progressive .nmsh decoder (WebAssembly).

/** The decoder's error codes (NmshError in format/nmsh_decoder.h). */
export type NmshErrorCode =
  | 'None' | 'BadMagic' | 'UnsupportedVersion' | 'ChecksumMismatch' | 'MalformedField'
  | 'TrailingBytes' | 'LimitExceeded' | 'Truncated' | 'OutOfMemory' | 'InvalidArgument' | 'NonFinite';

export declare const NMSH_ERRORS: readonly NmshErrorCode[];

/** Thrown by append()/finish() on a bad stream; sticky: later calls throw it again. */
export declare class NmshError extends Error {
  readonly name: 'NmshError';
  /** Which failure; `message` is the decoder's one-line detail naming chunk and field. */
  readonly code: NmshErrorCode;
  /** Thrown by append(): the levels that call completed before the error, else empty. */
  readonly levels: NmshLevel[];
}

export interface NmshLevelCounts {
  vertices: number;
  triangles: number;
}

/** The header chunk: known before any mesh is decoded, e.g. to preallocate. */
export interface NmshHeader {
  version: number;
  /** L: the stream has levels 0..L. */
  levelCount: number;
  /** L + 1 entries: counts of each level. */
  levels: NmshLevelCounts[];
  /** Bytes of magic, version and header chunk. */
  headerBytes: number;
  /** Informative: the mesh the encoder started from. */
  sourceVertices: number;
  sourceTriangles: number;
  /** Versions 1 to 5 only: null from format version 6 on, which does not carry it. */
  sourceBBoxMin: [number, number, number] | null;
  sourceBBoxMax: [number, number, number] | null;
}

/** One complete level: the base mesh (level 0) after `level` refinements. */
export interface NmshLevel {
  readonly level: number;
  readonly vertices: number;
  readonly triangles: number;
  /** Bytes of the stream that carry levels 0..level: magic, header and their chunks (skipped unknown chunks not counted). */
  readonly codedBytes: number;
  /** x, y, z per vertex: the decoder's doubles, bit-identical to the native decoder. */
  readonly positions: Float64Array;
  /** Three vertex indices per triangle (counter-clockwise). */
  readonly indices: Uint32Array;
  /**
   * True if positions/indices are views into WASM memory: valid only until the next
   * append/finish/dispose of the decoder that returned the level. Use copy() to keep it.
   */
  readonly isView: boolean;
  /**
   * What positionsF32() is relative to: the centre of the base mesh's bounding box (x, y, z,
   * float64), the same for every level of a stream. Draw with a model translation by it
   * (three.js: `mesh.position.fromArray(level.origin)`), so that a model far from (0, 0, 0)
   * keeps float32 precision relative to its own size.
   */
  readonly origin: Float64Array;
  /**
   * Positions minus `origin`, rounded to float32 (for WebGL); a view into WASM memory while
   * isView. positionsF32()[i] + origin[i % 3] equals positions[i] to float32 precision of
   * the model's extent, wherever the model is.
   */
  positionsF32(): Float32Array;
  /** A copy owning its buffers (survives later appends; transferable to another thread). */
  copy(): NmshLevel;
}

export interface NmshDecoderOptions {
  /** Reject streams with more vertices at any level (LimitExceeded) before allocating. */
  maxVertices?: number;
  /** Reject streams with more levels. */
  maxLevels?: number;
  /** Finish after this level; later bytes are ignored. */
  stopAfterLevel?: number;
  /**
   * Threaded build: elements per chunk of work shared with the helper thread (default
   * 4096; levels under four chunks stay on one thread). Small values are for tests.
   */
  threadGrain?: number;
}

/**
 * Loads the decoder once (call before `new NmshDecoder`). Default: dist/nmsh_decoder.wasm
 * next to nmsh.js; or a URL, a Response, the bytes, or a compiled module.
 */
export declare function initNmsh(
  source?: string | URL | Response | BufferSource | WebAssembly.Module,
  options?: NmshInitOptions): Promise<void>;

export interface NmshInitOptions {
  /**
   * Use the threaded build (dist/nmsh_decoder_mt.wasm, a helper Worker on shared memory)
   * where SharedArrayBuffer is available (a cross-origin isolated page, or Node); the
   * single-threaded build elsewhere. Same output bit for bit. Default: the single-threaded
   * build; a threaded module given as the source starts its helper unless this is false.
   */
  threads?: boolean;
}

/** Decoding threads of the loaded decoder: 2 once the threaded build's helper runs, else 1. */
export declare function decoderThreads(): number;

/** Push-model streaming decoder; one stream per object. */
export declare class NmshDecoder {
  constructor(options?: NmshDecoderOptions);
  /**
   * Appends received bytes (any split) and returns the levels they completed, coarsest
   * first (often none, sometimes several). The last one is a view (see NmshLevel.isView),
   * earlier ones are copies. Throws NmshError on a bad stream; levels that the same call
   * completed before the error are in its `levels`.
   */
  append(bytes: BufferSource): NmshLevel[];
  /** Declares the end of the input; throws NmshError('Truncated') unless the stream was complete. */
  finish(): void;
  /** Null until the header chunk was read. */
  readonly header: NmshHeader | null;
  /** The last complete level, -1 before the base mesh. */
  readonly level: number;
  /** NmshLevel.origin once the base mesh is decoded, else null. */
  readonly origin: Float64Array | null;
  /** True once the End chunk (or stopAfterLevel) was reached. */
  readonly finished: boolean;
  /** Bytes passed to append() so far. */
  readonly bytesReceived: number;
  /** The last complete level as views, or null before the base mesh. */
  current(): NmshLevel | null;
  /** codedBytes of level k once decoded (0 before the header). */
  codedBytesForLevel(k: number): number;
  /** Frees the WASM-side decoder; views it handed out become invalid. */
  dispose(): void;
}

/** Decodes a whole buffer and returns every level, copied. */
export declare function decodeAll(bytes: BufferSource, options?: NmshDecoderOptions):
  Promise<{ header: NmshHeader | null; levels: NmshLevel[] }>;

/** Messages of nmsh-worker.js (a module worker). */
export type NmshWorkerRequest =
  | { type: 'init'; wasm?: string | URL | WebAssembly.Module; id?: number }
  | { type: 'chunk'; bytes: Uint8Array; id?: number }
  | { type: 'end'; id?: number }
  | { type: 'reset'; id?: number };
export type NmshWorkerReply =
  | { type: 'header'; id?: number; header: NmshHeader }
  | { type: 'level'; id?: number; level: number; vertices: number; triangles: number; codedBytes: number;
      origin: Float64Array; positions: Float32Array; indices: Uint32Array }
  | { type: 'ready'; id?: number }
  | { type: 'done'; id?: number; threads: number }
  | { type: 'error'; id?: number; code: NmshErrorCode | 'Error'; message: string };
