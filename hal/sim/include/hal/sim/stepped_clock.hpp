// SPDX-License-Identifier: Apache-2.0
#pragma once
// A clock that only moves when told: replay, simulation and tests step time.
#include "hal/clock.hpp"

namespace followd::hal::sim {

class SteppedClock final : public Clock {
 public:
  explicit SteppedClock(core::Timestamp start = core::from_ns(1'000'000'000)) : now_(start) {}
  [[nodiscard]] core::Timestamp now() const override { return now_; }
  /// Advances to `deadline` at once (never backwards).
  void sleep_until(core::Timestamp deadline) override;
  void advance(core::Duration d) { now_ += d; }

 private:
  core::Timestamp now_;
};

}  // namespace followd::hal::sim
