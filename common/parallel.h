// parallel_for over an index range with plain std::threads (the target machine has
// 2 cores; no TBB needed). fn(begin, end) must only write to its own range's outputs.
#pragma once
#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace nmsh {

template <class Fn>
void parallel_for(size_t n, int threads, Fn&& fn, size_t min_per_thread = 256) {
  if (threads <= 1 || n < 2 * min_per_thread) {
    fn(size_t(0), n);
    return;
  }
  std::vector<std::thread> pool;
  const size_t chunk = (n + threads - 1) / threads;
  for (int i = 0; i < threads; ++i) {
    const size_t b = i * chunk, e = std::min(n, b + chunk);
    if (b < e) pool.emplace_back([&fn, b, e] { fn(b, e); });
  }
  for (auto& t : pool) t.join();
}

}  // namespace nmsh
