// The threaded decoder's second thread (format/decode_helper.h), started by nmsh.js's
// initNmsh() with the threaded build (dist/nmsh_decoder_mt.wasm). It is given the compiled
// module, the shared memory and the top of a stack block; it instantiates the module on
// that memory (the data were initialized by the decoder's instance), moves its stack
// pointer there and serves the decoder's jobs in nmsh_helper_main(), which never returns.
// Runs as a module Web Worker or a Node worker thread.
function start({ module, memory, stackTop }) {
  const imports = {
    env: { memory, emscripten_notify_memory_growth() {} },
    wasi_snapshot_preview1: { proc_exit(code) { throw new Error(`nmsh helper: exit ${code}`); } },
  };
  const ex = new WebAssembly.Instance(module, imports).exports;
  ex.stackRestore(stackTop);
  ex.nmsh_helper_main();
}

if (typeof self !== 'undefined' && typeof self.postMessage === 'function') {
  self.onmessage = (e) => start(e.data);
} else {
  const { parentPort } = await import('node:worker_threads');
  parentPort.once('message', start);
}
