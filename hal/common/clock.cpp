// SPDX-License-Identifier: Apache-2.0
#include <cerrno>
#include <ctime>

#include "hal/clock.hpp"

namespace followd::hal {

core::Timestamp MonotonicSystemClock::now() const { return core::MonotonicClock::now(); }

const Clock& monotonic_system_clock() noexcept {
  static const MonotonicSystemClock clock;
  return clock;
}

void MonotonicSystemClock::sleep_until(core::Timestamp deadline) {
  const auto ns = core::to_ns(deadline);
  timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace followd::hal
