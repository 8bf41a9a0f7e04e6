// SPDX-License-Identifier: Apache-2.0
#pragma once
// Counts global operator new calls (all threads) while a piece of code runs.
// Only in a test binary that links followd_counting_allocator (it replaces
// the global operator new/delete); see tests/support/CMakeLists.txt.
#include <cstdint>
#include <utility>

namespace followd::testing {

/// Arms and disarms the count; allocations while disarmed are not counted.
void start_counting_allocations() noexcept;
/// Disarms and returns how many allocations happened since the last start.
[[nodiscard]] std::uint64_t stop_counting_allocations() noexcept;

/// How many times `fn` (and any thread running meanwhile) called operator new.
template <class Fn>
[[nodiscard]] std::uint64_t count_allocations(Fn&& fn) {
  start_counting_allocations();
  std::forward<Fn>(fn)();
  return stop_counting_allocations();
}

}  // namespace followd::testing
