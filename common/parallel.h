// parallel_for over an index range on TBB's persistent worker pool, with load balancing
// (work stealing over grain-sized pieces). fn(begin, end) must only write to its own
// range's outputs and give each index the same result whatever range it is called with:
// then the output is bit-identical for any thread count (callers that reduce, like the
// distance, reduce fixed-size chunks in index order).
#pragma once
#include <algorithm>
#include <cstddef>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

namespace nmsh {

// Worker threads for a `threads` option: itself when positive, else every core this
// process may use (TBB reads the affinity mask and cgroup limits; a ThreadLimit caps it).
inline int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const auto cap = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  return std::max(1, std::min(tbb::info::default_concurrency(), static_cast<int>(cap)));
}

// A tool's --threads N for the whole process while this object lives: no pool runs more
// than N workers at once (N <= 0: no limit, every core).
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads)
      : limit_(tbb::global_control::max_allowed_parallelism,
               threads > 0 ? size_t(threads) : size_t(std::max(1, tbb::info::default_concurrency()))) {}

 private:
  tbb::global_control limit_;
};

// A fixed team of workers for many short parallel loops in a row (a simplification round
// runs thousands): one arena for all of them instead of one per call.
class Workers {
 public:
  explicit Workers(int threads) : threads_(resolve_threads(threads)), arena_(threads_) {}
  int count() const { return threads_; }

  // fn(begin, end) over [0, n) in grain-sized pieces on this team.
  template <class Fn>
  void parallel_for(size_t n, Fn&& fn, size_t grain = 256) {
    grain = std::max<size_t>(grain, 1);
    if (threads_ <= 1 || n <= grain) {
      if (n) fn(size_t(0), n);
      return;
    }
    arena_.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, n, grain),
                        [&](const tbb::blocked_range<size_t>& r) { fn(r.begin(), r.end()); });
    });
  }

 private:
  int threads_;
  tbb::task_arena arena_;
};

// One loop on a team of `threads` workers of its own.
template <class Fn>
void parallel_for(size_t n, int threads, Fn&& fn, size_t grain = 256) {
  Workers(threads).parallel_for(n, fn, grain);
}

// f() and g() at once (both on the calling thread, in that order, when threads == 1).
template <class F, class G>
void parallel_invoke(int threads, F&& f, G&& g) {
  if (resolve_threads(threads) <= 1) {
    f();
    g();
    return;
  }
  tbb::task_arena arena(resolve_threads(threads));
  arena.execute([&] { tbb::parallel_invoke(f, g); });
}

}  // namespace nmsh
