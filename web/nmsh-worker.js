// A module Web Worker that decodes an .nmsh stream off the main thread:
//   const w = new Worker(new URL('nmsh-worker.js', import.meta.url), { type: 'module' });
//   w.postMessage({ type: 'chunk', bytes, id }, [bytes.buffer]);  // as pieces arrive
//   w.postMessage({ type: 'end' });                              // after the last piece
// It answers { type: 'header', header }, { type: 'level', id, level, vertices, triangles,
// codedBytes, origin, positions: Float32Array relative to origin, indices: Uint32Array } (buffers transferred, so one
// copy out of WASM memory and none across threads; `id` is the chunk that completed the
// level), then { type: 'done', threads } (the decoder's threads: 2 with the threaded build's helper) or { type: 'error', code, message }. Every reply carries
// the `id` of the request it answers. { type: 'reset' } starts a new stream; { type: 'init',
// wasm } loads the decoder ahead of the first chunk and answers { type: 'ready' }; `wasm`
// (optional) is another .wasm URL or a compiled WebAssembly.Module (the viewer compiles the
// module while the worker's scripts load, so the worker only instantiates it).
import { initNmsh, NmshDecoder, decoderThreads } from './nmsh.js';

let dec = null, failed = false, wasmUrl;

function post(msg, transfer) { self.postMessage(msg, transfer ?? []); }

function fail(e, id) {
  failed = true;
  post({ type: 'error', id, code: e.code ?? 'Error', message: e.message });
}

async function decoder() {
  await initNmsh(wasmUrl);
  if (!dec) dec = new NmshDecoder();
  return dec;
}

// Messages are handled one after the other, in order, even across the awaited init.
let queue = Promise.resolve();
self.onmessage = (ev) => { queue = queue.then(() => handle(ev.data)); };

async function handle(msg) {
  if (msg.type === 'init') {
    wasmUrl = msg.wasm;
    return initNmsh(wasmUrl).then(() => post({ type: 'ready', id: msg.id }), (e) => fail(e, msg.id));
  }
  if (msg.type === 'reset') {
    dec?.dispose();
    dec = null;
    failed = false;
    return;
  }
  if (failed) return;
  try {
    const d = await decoder();
    if (msg.type === 'chunk') {
      const hadHeader = d.header !== null;
      let levels, error = null;
      try {
        levels = d.append(msg.bytes);
      } catch (e) {
        levels = e.levels ?? [];  // a stream failing in level k still shows levels below k
        error = e;
      }
      if (!hadHeader && d.header) post({ type: 'header', id: msg.id, header: d.header });
      for (const l of levels) {
        const positions = l.positionsF32().slice(), indices = l.indices.slice();
        post({ type: 'level', id: msg.id, level: l.level, vertices: l.vertices, triangles: l.triangles,
               codedBytes: l.codedBytes, origin: l.origin, positions, indices }, [positions.buffer, indices.buffer]);
      }
      if (error) throw error;
      if (d.finished) post({ type: 'done', id: msg.id, threads: decoderThreads() });
    } else if (msg.type === 'end') {
      d.finish();
      post({ type: 'done', id: msg.id, threads: decoderThreads() });
    }
  } catch (e) {
    fail(e, msg.id);
  }
}
