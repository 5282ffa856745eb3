#!/usr/bin/env node
// Static file server for the viewer, the tests and the benchmark (loopback only, no
// dependencies). Serves the repository root, so /web/viewer/ can load /corpus/... and
// /build/web/... streams. A query `?chunk=BYTES&delay=MS` on any file sends it in pieces
// of BYTES every MS milliseconds, to watch (and test) progressive streaming; `?hold=BYTES&key=K`
// sends the first BYTES and the rest only once /__release?key=K is requested (tests).
//   node web/serve.js [--port 8080]      then open http://127.0.0.1:8080/web/viewer/
import { createServer } from 'node:http';
import { createReadStream, promises as fs } from 'node:fs';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css', '.json': 'application/json', '.wasm': 'application/wasm', '.png': 'image/png',
  '.txt': 'text/plain; charset=utf-8', '.ts': 'text/plain; charset=utf-8',
};

export function startServer({ root = resolve(fileURLToPath(import.meta.url), '../..'), port = 0, quiet = true } = {}) {
  const held = new Map();  // key -> function sending the rest of a held response
  const server = createServer(async (req, res) => {
    const url = new URL(req.url, 'http://localhost');
    if (url.pathname === '/__release') {
      const key = url.searchParams.get('key'), release = held.get(key);
      held.delete(key);
      release?.();
      return end(res, release ? 200 : 404);
    }
    const path = normalize(join(root, decodeURIComponent(url.pathname)));
    if (path !== root && !path.startsWith(root + sep)) return end(res, 403);
    let file = path, st;
    try {
      st = await fs.stat(file);
      if (st.isDirectory()) st = await fs.stat((file = join(file, 'index.html')));
    } catch {
      return end(res, 404);
    }
    res.setHeader('Content-Type', TYPES[extname(file)] ?? 'application/octet-stream');
    res.setHeader('Content-Length', st.size);
    res.setHeader('Cache-Control', 'no-store');
    // Cross-origin isolation, so that pages get SharedArrayBuffer: the threaded decoder
    // (nmsh.js initNmsh(..., {threads: true})). Everything served is same-origin.
    res.setHeader('Cross-Origin-Opener-Policy', 'same-origin');
    res.setHeader('Cross-Origin-Embedder-Policy', 'require-corp');
    if (!quiet) console.log(req.method, url.pathname + url.search);
    if (req.method === 'HEAD') return res.end();
    const chunk = Number(url.searchParams.get('chunk')), delay = Number(url.searchParams.get('delay'));
    const hold = Number(url.searchParams.get('hold'));
    if (hold >= 0 && url.searchParams.has('hold')) {
      const data = await fs.readFile(file);
      res.flushHeaders();
      res.write(data.subarray(0, hold));
      held.set(url.searchParams.get('key') ?? '', () => res.end(data.subarray(hold)));
      return;
    }
    if (!(chunk > 0)) return createReadStream(file).pipe(res);
    const data = await fs.readFile(file);
    res.flushHeaders();
    let pos = 0;
    const next = () => {
      if (res.destroyed) return;
      res.write(data.subarray(pos, (pos += chunk)));
      if (pos < data.length) setTimeout(next, delay || 0);
      else res.end();
    };
    next();
  });
  return new Promise((ok) => server.listen(port, '127.0.0.1', () => ok(server)));
}

function end(res, code) {
  res.statusCode = code;
  res.end(code === 200 ? 'ok' : code === 404 ? 'not found' : 'forbidden');
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const i = process.argv.indexOf('--port');
  const server = await startServer({ port: i > 0 ? Number(process.argv[i + 1]) : 8080, quiet: false });
  const { port } = server.address();
  console.log(`serving the repository on http://127.0.0.1:${port}/web/viewer/ (Ctrl-C stops)`);
}
