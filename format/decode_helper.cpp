#include "format/decode_helper.h"

#if !defined(__wasm__)
#include <thread>
#endif
#if defined(__linux__)
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <climits>
#endif

namespace nmsh {

// posted counts the jobs handed out (and the stop request), done the last one the helper
// is through with. job is the posted job's state, (its number << 2) | phase: kPosted
// until the helper takes it (kRunning) or the decoder withdraws it (kIdle: a helper that
// was not scheduled in time costs no wait; its chunks were all done by the decoder's
// thread). fn and arg are written before the job is released and read after the helper's
// take acquires it.
struct DecodeHelper::Control {
  std::atomic<uint32_t> posted{0}, done{0};
  std::atomic<uint32_t> job{0};
  std::atomic<uint32_t> alive{0}, stop{0};
  Fn fn = nullptr;
  void* arg = nullptr;
};

namespace {

constexpr uint32_t kIdle = 0, kPosted = 1, kRunning = 2;

// A short spin before sleeping: between the jobs of one level the gap is microseconds.
// (100,000 spins in WASM, about 0.1-0.2 ms, measured no different in Node under load 16.)
constexpr int kSpins = 4000;

inline void relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

#if defined(__wasm__)
#if defined(NMSH_WASM_THREADS)
// memory.atomic.wait32 blocks only in a Worker (the helper); the decoder's thread may be
// a page's main thread, where waiting traps, so it spins (join() waits for one job).
void sleep_while(std::atomic<uint32_t>& a, uint32_t v) {
  __builtin_wasm_memory_atomic_wait32(reinterpret_cast<int32_t*>(&a), int32_t(v), -1);
}
void wake(std::atomic<uint32_t>& a) { __builtin_wasm_memory_atomic_notify(reinterpret_cast<int32_t*>(&a), 1); }
#else
void sleep_while(std::atomic<uint32_t>&, uint32_t) {}
void wake(std::atomic<uint32_t>&) {}
#endif
#elif defined(__linux__)
// The futex itself: libstdc++ 12's std::atomic::wait lost a wake-up here (both threads
// asleep on a value that had changed).
void sleep_while(std::atomic<uint32_t>& a, uint32_t v) {
  syscall(SYS_futex, reinterpret_cast<uint32_t*>(&a), FUTEX_WAIT_PRIVATE, v, nullptr, nullptr, 0);
}
void wake(std::atomic<uint32_t>& a) {
  syscall(SYS_futex, reinterpret_cast<uint32_t*>(&a), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr, 0);
}
#else
void sleep_while(std::atomic<uint32_t>& a, uint32_t v) {
  if (a.load(std::memory_order_acquire) == v) std::this_thread::yield();
}
void wake(std::atomic<uint32_t>&) {}
#endif

// `seen`: the jobs posted before this thread runs that are not for it (none natively: the
// decoder may post its first job before the new thread gets here; in WASM, posts wait
// for `alive`).
void serve(DecodeHelper::Control& c, uint32_t seen) {
  c.alive.store(1, std::memory_order_release);
  for (;;) {
    uint32_t g;
    for (int spins = 0; (g = c.posted.load(std::memory_order_acquire)) == seen;)
      if (++spins < kSpins) relax();
      else sleep_while(c.posted, seen);
    seen = g;
    if (c.stop.load(std::memory_order_acquire)) return;
    uint32_t expected = g << 2 | kPosted;  // not withdrawn, and not a later job's
    if (c.job.compare_exchange_strong(expected, g << 2 | kRunning, std::memory_order_acq_rel))
      c.fn(c.arg);
    c.done.store(g, std::memory_order_release);
    wake(c.done);
  }
}

#if defined(__wasm__)
DecodeHelper::Control g_module_helper;  // the one helper Worker of this module instance
#endif

}  // namespace

#if defined(__wasm__)
struct DecodeHelper::Thread {};

void serve_module_helper() { serve(g_module_helper, g_module_helper.posted.load(std::memory_order_acquire)); }

DecodeHelper::DecodeHelper() : c_(&g_module_helper) {}
DecodeHelper::~DecodeHelper() { join(); }
bool DecodeHelper::available() const {
#if defined(NMSH_WASM_THREADS)
  return c_->alive.load(std::memory_order_acquire) != 0;
#else
  return false;
#endif
}
#else
struct DecodeHelper::Thread {
  Control control;
  std::thread thread;
};

DecodeHelper::DecodeHelper() {
  try {
    auto t = std::make_unique<Thread>();
    t->thread = std::thread(serve, std::ref(t->control), 0u);
    thread_ = std::move(t);
    c_ = &thread_->control;
  } catch (...) {  // no thread (resource limits): the decoder works alone
    thread_.reset();
    c_ = nullptr;
  }
}

DecodeHelper::~DecodeHelper() {
  if (!thread_) return;
  join();
  c_->stop.store(1, std::memory_order_release);
  c_->posted.fetch_add(1, std::memory_order_acq_rel);
  wake(c_->posted);
  thread_->thread.join();
}

bool DecodeHelper::available() const { return c_ != nullptr; }
#endif

void DecodeHelper::post(Fn fn, void* arg) {
  c_->fn = fn;
  c_->arg = arg;
  const uint32_t g = c_->posted.load(std::memory_order_relaxed) + 1;
  c_->job.store(g << 2 | kPosted, std::memory_order_release);
  c_->posted.store(g, std::memory_order_release);
  wake(c_->posted);
  pending_ = true;
}

void DecodeHelper::join() {
  if (!pending_) return;
  pending_ = false;
  const uint32_t g = c_->posted.load(std::memory_order_relaxed);
  uint32_t expected = g << 2 | kPosted;
  if (c_->job.compare_exchange_strong(expected, g << 2 | kIdle, std::memory_order_acq_rel))
    return;  // withdrawn before the helper took it: it will not touch the job
  pending_ = true;
  for (int spins = 0;;) {
    const uint32_t d = c_->done.load(std::memory_order_acquire);
    if (d == g) break;
#if defined(__wasm__)
    (void)spins;
#else
    if (++spins < kSpins) relax();
    else sleep_while(c_->done, d);
#endif
  }
  pending_ = false;
}

}  // namespace nmsh
