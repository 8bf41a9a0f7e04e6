// SPDX-License-Identifier: Apache-2.0
#pragma once
// Time source, so replay, simulation and tests can step time.
#include "core/time.hpp"

namespace followd::hal {

class Clock {
 public:
  virtual ~Clock() = default;
  [[nodiscard]] virtual core::Timestamp now() const = 0;
  /// Blocks until `deadline` (absolute). A stepped clock returns at once
  /// after advancing to the deadline.
  virtual void sleep_until(core::Timestamp deadline) = 0;
};

/// CLOCK_MONOTONIC with clock_nanosleep(TIMER_ABSTIME).
class MonotonicSystemClock final : public Clock {
 public:
  [[nodiscard]] core::Timestamp now() const override;
  void sleep_until(core::Timestamp deadline) override;
};

/// The one CLOCK_MONOTONIC for whoever only reads the time and defaults to
/// the system's (the clock has no state: one instance serves every user).
[[nodiscard]] const Clock& monotonic_system_clock() noexcept;

}  // namespace followd::hal
