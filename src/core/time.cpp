// SPDX-License-Identifier: Apache-2.0
#include "core/time.hpp"

#include <ctime>

namespace followd::core {

MonotonicClock::time_point MonotonicClock::now() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return time_point{duration{static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec}};
}

}  // namespace followd::core
