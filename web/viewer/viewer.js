// The progressive viewer: streams an .nmsh (fetch's ReadableStream or a dropped file's
// stream) into nmsh-worker.js and draws each level with WebGL2 as soon as it is decoded.
// No build step: plain ES modules. State for tests and the benchmark: window.nmshViewer.
import { createRenderer } from './renderer.js';

const $ = (id) => document.getElementById(id);
const canvas = $('view');
const renderer = createRenderer(canvas);
const slider = $('slider');

const viewer = {
  file: null, total: 0, received: 0, header: null,
  // Per level: counts, codedBytes, and times (performance.now()): its last byte arrived, its
  // mesh came back from the worker, the frame after the one that drew it began (on screen).
  levels: [],       // { level, vertices, triangles, codedBytes, arrivedAt, decodedAt, drawnAt, receivedAtDraw }
  shown: -1, done: false, error: null,
  mvp: () => renderer.mvp(),
  load: (url) => loadUrl(url),
  loadStream: (stream, name, size) => run(stream, name, size),
};
window.nmshViewer = viewer;
viewer.renderer = renderer;  // for the tests and the benchmark

// One worker for the page, started (and its WASM compiled) before the first byte arrives.
// Requests carry increasing ids; replies to requests of an earlier stream are ignored.
const worker = new Worker(new URL('../nmsh-worker.js', import.meta.url), { type: 'module' });
let nextId = 0, streamStart = 0, generation = 0;
const arrival = new Map();  // chunk id -> performance.now() when its bytes arrived
worker.onmessage = (ev) => { if (ev.data.id >= streamStart) onWorker(ev.data); };
worker.onerror = (ev) => showError(`decoder worker failed: ${ev.message ?? 'unknown error'}`);
worker.postMessage({ type: 'init', id: nextId++ });
let markReady;
viewer.ready = new Promise((ok) => { markReady = ok; });  // the worker's decoder is loaded

function onWorker(msg) {
  if (msg.type === 'ready') {
    markReady();
  } else if (msg.type === 'header') {
    viewer.header = msg.header;
  } else if (msg.type === 'level') {
    const entry = { level: msg.level, vertices: msg.vertices, triangles: msg.triangles, codedBytes: msg.codedBytes,
                    arrivedAt: arrival.get(msg.id) ?? performance.now(), decodedAt: performance.now(), drawnAt: null,
                    receivedAtDraw: null };
    viewer.levels.push(entry);
    renderer.addLevel(msg.positions, msg.indices, viewer.header);
    slider.max = String(viewer.levels.length - 1);
    slider.disabled = false;
    // Follow the stream unless the user went back to an older level.
    if (viewer.shown === -1 || Number(slider.value) === viewer.levels.length - 2) show(viewer.levels.length - 1);
    updateOverlay();
  } else if (msg.type === 'done') {
    viewer.done = true;
    updateOverlay();
  } else if (msg.type === 'error') {
    showError(`${msg.code}: ${msg.message}`);
  }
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
  worker.postMessage({ type: 'reset', id: nextId++ });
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
  try {
    for (;;) {
      const { value, done } = await reader.read();
      if (gen !== generation) return reader.cancel();  // another file was loaded meanwhile
      if (done) break;
      const id = nextId++;
      arrival.set(id, performance.now());
      viewer.received += value.byteLength;
      worker.postMessage({ type: 'chunk', bytes: value, id }, [value.buffer]);
      updateOverlay();
    }
    worker.postMessage({ type: 'end', id: nextId++ });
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
