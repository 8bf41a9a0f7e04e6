// SPDX-License-Identifier: Apache-2.0
// Replacement global allocation functions: count while armed, then malloc.
#include "support/counting_allocator.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<bool> g_counting{false};
std::atomic<std::uint64_t> g_allocations{0};
}  // namespace

namespace followd::testing {

void start_counting_allocations() noexcept {
  g_allocations.store(0);
  g_counting.store(true);
}

std::uint64_t stop_counting_allocations() noexcept {
  g_counting.store(false);
  return g_allocations.load();
}

}  // namespace followd::testing

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
