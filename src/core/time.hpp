// SPDX-License-Identifier: Apache-2.0
#pragma once
// Monotonic time for every message in followd. CLOCK_MONOTONIC is the clock
// V4L2 stamps frames with and the clock clock_nanosleep(TIMER_ABSTIME) waits
// on, so capture, vision and servo stamps are directly comparable.
#include <chrono>
#include <cstdint>

namespace followd::core {

struct MonotonicClock {
  using rep = std::int64_t;
  using period = std::nano;
  using duration = std::chrono::nanoseconds;
  using time_point = std::chrono::time_point<MonotonicClock, duration>;
  static constexpr bool is_steady = true;
  /// CLOCK_MONOTONIC now. Real-time safe (vDSO, no allocation).
  static time_point now() noexcept;
};

using Timestamp = MonotonicClock::time_point;
using Duration = MonotonicClock::duration;

/// Seconds as a double, for maths and printing.
constexpr double to_seconds(Duration d) noexcept { return std::chrono::duration<double>(d).count(); }
constexpr Duration from_seconds(double s) noexcept {
  return std::chrono::duration_cast<Duration>(std::chrono::duration<double>(s));
}
/// Nanoseconds since the clock's epoch (boot), for logs and JSON.
constexpr std::int64_t to_ns(Timestamp t) noexcept { return t.time_since_epoch().count(); }
constexpr Timestamp from_ns(std::int64_t ns) noexcept { return Timestamp{Duration{ns}}; }

}  // namespace followd::core
