// The progressive viewer: streams an .nmsh (fetch's ReadableStream or a dropped file's
// stream) into nmsh-worker.js and draws each level with WebGL2 as soon as it is decoded.
// The base mesh (level 0) is also decoded on this thread, as its bytes are read: it is
// tiny (under a millisecond), and two thread hops to the worker and back cost 10-40 ms on
// a loaded machine. No build step: plain ES modules. State for tests and the benchmark:
// window.nmshViewer.
import { initNmsh, NmshDecoder } from '../nmsh.js';
import { createRenderer } from './renderer.js';

// The decoder's WASM is compiled once for the page while it downloads, before anything
// else: the worker gets the compiled module (no fetch and compile of its own after its
// scripts load) and this thread instantiates it for the base mesh.
// index.html starts it before the module scripts load (window.nmshDecoderModule).
// With the threaded build (a cross-origin isolated page) the worker runs its helper thread;
// this thread's decoder only decodes the base mesh and needs none.
const compiled = window.nmshDecoderModule ?? compileDecoder(new URL(
  self.crossOriginIsolated ? '../dist/nmsh_decoder_mt.wasm' : '../dist/nmsh_decoder.wasm', import.meta.url));
const mainReady = compiled.then((module) => initNmsh(module, { threads: false }));
mainReady.catch(() => {});  // the worker reports a decoder that cannot load

async function compileDecoder(url) {
  const res = await fetch(url);
  if (!res.ok) throw new Error(`cannot load the decoder (${res.status} ${url})`);
  if (WebAssembly.compileStreaming && res.headers.get('content-type') === 'application/wasm')
    return WebAssembly.compileStreaming(res);
  return WebAssembly.compile(await res.arrayBuffer());
}

// One worker for the page, started (with the compiled WASM) before the first byte arrives.
// Requests carry increasing ids; replies to requests of an earlier stream are ignored.
// Messages wait for the init message (posted once the module compiled), keeping their order.
const worker = new Worker(new URL('../nmsh-worker.js', import.meta.url), { type: 'module' });
let nextId = 0, streamStart = 0, generation = 0;
const arrival = new Map();  // chunk id -> performance.now() when its bytes arrived
worker.onmessage = (ev) => { if (ev.data.id >= streamStart) onWorker(ev.data); };
worker.onerror = (ev) => showError(`decoder worker failed: ${ev.message ?? 'unknown error'}`);
const initId = nextId++;
const workerInit = compiled.then((module) => worker.postMessage({ type: 'init', wasm: module, id: initId }),
                                 () => worker.postMessage({ type: 'init', id: initId }));  // it fails and says why
const toWorker = (msg, transfer) => workerInit.then(() => worker.postMessage(msg, transfer ?? []));

const $ = (id) => document.getElementById(id);
const canvas = $('view');
const renderer = createRenderer(canvas);
const slider = $('slider');

const viewer = {
  file: null, total: 0, received: 0, header: null,
  // Per level: counts, codedBytes, and times (performance.now()): its last byte arrived, its
  // mesh was decoded (here for level 0, else back from the worker), the frame after the one
  // that drew it began (on screen).
  levels: [],       // { level, vertices, triangles, codedBytes, arrivedAt, decodedAt, drawnAt, receivedAtDraw }
  shown: -1, done: false, error: null,
  mvp: () => renderer.mvp(),
  load: (url) => loadUrl(url),
  loadStream: (stream, name, size) => run(stream, name, size),
};
window.nmshViewer = viewer;
viewer.renderer = renderer;  // for the tests and the benchmark

let markReady;
viewer.ready = new Promise((ok) => { markReady = ok; });  // the worker's decoder is loaded

function onWorker(msg) {
  if (msg.type === 'ready') {
    markReady();
  } else if (msg.type === 'header') {
    viewer.header ??= msg.header;
  } else if (msg.type === 'level') {
    if (viewer.levels.some((l) => l.level === msg.level)) return;  // the base mesh, decoded here already
    addLevel(msg, msg.positions, msg.indices, arrival.get(msg.id));
  } else if (msg.type === 'done') {
    viewer.done = true;
    viewer.threads = msg.threads;
    updateOverlay();
  } else if (msg.type === 'error') {
    showError(`${msg.code}: ${msg.message}`);
  }
}

function addLevel(l, positions, indices, arrivedAt) {
  const entry = { level: l.level, vertices: l.vertices, triangles: l.triangles, codedBytes: l.codedBytes,
                  arrivedAt: arrivedAt ?? performance.now(), decodedAt: performance.now(), drawnAt: null,
                  receivedAtDraw: null };
  viewer.levels.push(entry);
  renderer.addLevel(positions, indices, l.origin);
  slider.max = String(viewer.levels.length - 1);
  slider.disabled = false;
  // Follow the stream unless the user went back to an older level.
  if (viewer.shown === -1 || Number(slider.value) === viewer.levels.length - 2) show(viewer.levels.length - 1);
  updateOverlay();
}

// This thread's decoder of the current stream's base mesh; null once it is shown (or the
// stream failed there: the worker, decoding the same bytes, reports the error).
let baseDecoder = null;

function decodeBase(bytes, arrivedAt) {
  try {
    const levels = baseDecoder.append(bytes);
    viewer.header ??= baseDecoder.header;
    // The level's arrays are views into WASM memory: the renderer copies them into GL buffers now.
    for (const l of levels) addLevel(l, l.positionsF32(), l.indices, arrivedAt);
    if (!baseDecoder.finished) return;
  } catch {
    // reported by the worker
  }
  baseDecoder.dispose();
  baseDecoder = null;
}

function show(i) {
  viewer.shown = i;
  slider.value = String(i);
  updateOverlay();
  renderer.show(i, () => {
    const l = viewer.levels[i];
    if (l && l.drawnAt === null) {
      l.drawnAt = performance.now();
      l.receivedAtDraw = viewer.received;
    }
    updateOverlay();
  });
}

slider.addEventListener('input', () => show(Number(slider.value)));

function fmt(n) { return n.toLocaleString('en-US'); }

function updateOverlay() {
  $('o-file').textContent = viewer.file ?? '–';
  $('o-bytes').textContent = viewer.total ? `${fmt(viewer.received)} / ${fmt(viewer.total)}` : fmt(viewer.received);
  const l = viewer.levels[viewer.shown];
  const L = viewer.header ? viewer.header.levelCount : '?';
  $('o-level').textContent = l ? `${l.level} of ${L}${viewer.done ? '' : ' (streaming)'}` : '–';
  $('o-vertices').textContent = l ? fmt(l.vertices) : '–';
  $('o-triangles').textContent = l ? fmt(l.triangles) : '–';
  $('o-time').textContent = l && l.drawnAt !== null ? `${(l.drawnAt - l.arrivedAt).toFixed(1)} ms of its bytes` : '–';
}

function showError(text) {
  viewer.error = text;
  const e = $('error');
  e.textContent = `Error: ${text}`;
  e.hidden = false;
}

function reset(name, size) {
  ++generation;
  streamStart = nextId;
  toWorker({ type: 'reset', id: nextId++ });
  baseDecoder?.dispose();
  baseDecoder = null;
  arrival.clear();
  renderer.clear();
  Object.assign(viewer, { file: name, total: size || 0, received: 0, header: null, levels: [], shown: -1, done: false, error: null });
  slider.max = '0';
  slider.value = '0';
  slider.disabled = true;
  $('error').hidden = true;
  updateOverlay();
}

async function run(stream, name, size) {
  reset(name, size);
  const gen = generation;
  const reader = stream.getReader();
  let base = true;  // level 0 not decoded here yet
  try {
    for (;;) {
      const { value, done } = await reader.read();
      if (gen !== generation) return reader.cancel();  // another file was loaded meanwhile
      if (done) break;
      const id = nextId++, arrivedAt = performance.now();
      arrival.set(id, arrivedAt);
      viewer.received += value.byteLength;
      if (base) {
        // The wait for the WASM (only if the first bytes beat its compile) counts in the level's time.
        if (!baseDecoder) {
          const d = await mainReady.then(() => new NmshDecoder({ stopAfterLevel: 0 }), () => null);
          if (gen !== generation) {
            d?.dispose();
            return reader.cancel();
          }
          baseDecoder = d;
        }
        if (baseDecoder) decodeBase(value, arrivedAt);
        base = baseDecoder !== null;
      }
      toWorker({ type: 'chunk', bytes: value, id }, [value.buffer]);
      updateOverlay();
    }
    toWorker({ type: 'end', id: nextId++ });
  } catch (e) {
    if (gen === generation) showError(`reading ${name} failed: ${e.message}`);
  }
}

async function loadUrl(url) {
  const name = decodeURIComponent(new URL(url, location.href).pathname.split('/').pop());
  let res;
  try {
    res = await fetch(url);
  } catch (e) {
    reset(name, 0);
    return showError(`cannot fetch ${url}: ${e.message}`);
  }
  if (!res.ok || !res.body) {
    reset(name, 0);
    return showError(`cannot fetch ${url}: HTTP ${res.status} ${res.statusText}`);
  }
  await run(res.body, name, Number(res.headers.get('content-length')) || 0);
}

// Drag and drop: a dropped File streams through the same path.
document.addEventListener('dragover', (e) => { e.preventDefault(); document.body.classList.add('dragging'); });
document.addEventListener('dragleave', () => document.body.classList.remove('dragging'));
document.addEventListener('drop', (e) => {
  e.preventDefault();
  document.body.classList.remove('dragging');
  const file = e.dataTransfer?.files?.[0];
  if (file) run(file.stream(), file.name, file.size);
});

const src = new URLSearchParams(location.search).get('src') ?? 'samples/spot.nmsh';
if (src) loadUrl(src);
