// Counts heap allocations while g_counting is true: global operator new (std containers,
// strings, make_unique) plus malloc / calloc / realloc wrapped at link time, because Eigen
// allocates through std::malloc. Include it in exactly one file of a test binary, and link that
// binary with sc_count_allocations(TARGET) (tests/CMakeLists.txt: -Wl,--wrap=malloc,...).
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
void CountAllocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void* __wrap_malloc(std::size_t n) {
  CountAllocation();
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t n, std::size_t m) {
  CountAllocation();
  return __real_calloc(n, m);
}
void* __wrap_realloc(void* p, std::size_t n) {
  CountAllocation();
  return __real_realloc(p, n);
}
}

// The replacements pair malloc with free, which GCC's -Wmismatched-new-delete cannot see through
// once they are inlined at the call sites.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) {
  CountAllocation();
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
