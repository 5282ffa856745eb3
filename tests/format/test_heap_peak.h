// Heap accounting for one test binary: include in exactly one .cpp of it (it replaces
// the global operator new and delete). peak_during(f) is the largest heap growth while
// f runs, so a test can assert how much memory a call takes without wall clocks.
#pragma once
#include <cstdlib>
#include <new>

namespace {
size_t g_live = 0, g_peak = 0;
constexpr size_t kHead = 16;  // keeps the payload 16-byte aligned
void* counted_alloc(size_t n) {
  void* p = std::malloc(n + kHead);
  if (!p) return nullptr;
  *static_cast<size_t*>(p) = n;
  g_live += n;
  if (g_live > g_peak) g_peak = g_live;
  return static_cast<char*>(p) + kHead;
}
void counted_free(void* q) {
  if (!q) return;
  void* p = static_cast<char*>(q) - kHead;
  g_live -= *static_cast<size_t*>(p);
  std::free(p);
}
}  // namespace

void* operator new(size_t n) {
  if (void* p = counted_alloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n) { return operator new(n); }
void* operator new(size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void* operator new[](size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void operator delete(void* p) noexcept { counted_free(p); }
void operator delete[](void* p) noexcept { counted_free(p); }
void operator delete(void* p, size_t) noexcept { counted_free(p); }
void operator delete[](void* p, size_t) noexcept { counted_free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { counted_free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { counted_free(p); }

namespace {

// Peak heap growth while `f` runs.
template <class F>
size_t peak_during(F&& f) {
  const size_t base = g_live;
  g_peak = g_live;
  f();
  return g_peak - base;
}

}  // namespace
