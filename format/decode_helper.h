// A second thread for the stream decoder (NmshStreamDecoder::set_threads(2)): it runs
// one posted job at a time while the decoder's own thread goes on, e.g. the next level's
// topology during the entropy decoding, or half of a per-element loop. Every job writes
// elements the other thread does not touch, so the output is the single-threaded one bit
// for bit. Jobs never allocate: the decoder sizes every array before it posts one (in
// WASM the helper is another instance of the module on the same shared memory, and
// emscripten's malloc there is not thread-safe).
//
// Native: a std::thread per helper. WASM (the threaded build, web/build.sh): the thread
// is a Web Worker that nmsh.js starts; it calls nmsh_helper_main(), which serves the one
// module-wide helper; available() is false until it runs, and a decoder then works alone.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <memory>

namespace nmsh {

class DecodeHelper {
 public:
  using Fn = void (*)(void*);
  // Starts (native) or attaches to (WASM) the helper thread; available() tells whether
  // there is one (a failed std::thread start, a single-threaded build or no worker: no).
  DecodeHelper();
  ~DecodeHelper();
  DecodeHelper(const DecodeHelper&) = delete;
  DecodeHelper& operator=(const DecodeHelper&) = delete;

  bool available() const;
  // Runs fn(arg) on the helper. At most one job at a time: join() before the next.
  void post(Fn fn, void* arg);
  // Waits until the posted job has finished (returns at once if none is pending).
  void join();

  // Runs body(begin, end) over [0, n) in chunks of `chunk` elements, on both threads
  // (each claims the next chunk when it is free, so a busy or descheduled helper only
  // costs its share) or on this one alone without a helper. Returns when all are done.
  // `before` (optional) runs on this thread first, while the helper starts on the chunks.
  template <class Body>
  void split(size_t n, size_t chunk, Body& body) {
    split(n, chunk, body, [] {});
  }
  template <class Body, class Before>
  void split(size_t n, size_t chunk, Body& body, const Before& before) {
    if (!available() || n <= chunk) {
      before();
      if (n) body(size_t(0), n);
      return;
    }
    struct Shared {
      Body* body;
      size_t n, chunk;
      std::atomic<size_t> next{0};
      void run() {
        for (size_t b; (b = next.fetch_add(chunk, std::memory_order_relaxed)) < n;)
          (*body)(b, b + chunk < n ? b + chunk : n);
      }
    } shared{&body, n, chunk};
    post([](void* p) { static_cast<Shared*>(p)->run(); }, &shared);
    std::exception_ptr failed;  // e.g. bad_alloc from `before`: rethrown once the helper is done
    try {
      before();
    } catch (...) {
      failed = std::current_exception();
    }
    shared.run();
    join();
    if (failed) std::rethrow_exception(failed);
  }

  struct Control;  // shared with the helper thread (decode_helper.cpp)

 private:
  Control* c_ = nullptr;
  bool pending_ = false;
  struct Thread;
  std::unique_ptr<Thread> thread_;  // native only
};

#if defined(__wasm__)
// The helper Worker's entry (exported by web/src/nmsh_wasm.cpp): serves the module's
// helper until the Worker is terminated.
void serve_module_helper();
#endif

}  // namespace nmsh
