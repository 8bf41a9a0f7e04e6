// SPDX-License-Identifier: Apache-2.0
#include "hal/sim/stepped_clock.hpp"

namespace followd::hal::sim {

void SteppedClock::sleep_until(core::Timestamp deadline) {
  if (deadline > now_) now_ = deadline;
}

}  // namespace followd::hal::sim
