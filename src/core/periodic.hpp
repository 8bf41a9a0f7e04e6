// SPDX-License-Identifier: Apache-2.0
#pragma once
// Fixed-rate schedule on absolute deadlines (the timing half of a periodic
// loop; the sleeping half is whoever owns a clock: hal::Clock::sleep_until,
// i.e. clock_nanosleep(TIMER_ABSTIME) or a stepped clock). Deadlines are
// start + k * period, so error never accumulates. A late wake-up counts an
// overrun and skips the missed deadlines instead of bursting to catch up:
//
//   core::PeriodicSchedule sched(period, clock.now());
//   for (;;) {
//     clock.sleep_until(sched.deadline());
//     const core::Tick t = sched.wake(clock.now());   // t.lateness -> jitter
//     do_work();
//   }
//
// Pure arithmetic: no allocation, no system calls.
#include <cstdint>

#include "core/time.hpp"

namespace followd::core {

struct Tick {
  Timestamp deadline{};       ///< the deadline this wake-up serves
  Duration lateness{};        ///< wake time minus deadline (>= 0 with a real clock)
  std::uint64_t skipped = 0;  ///< whole periods missed before this one (0 = on time)
};

class PeriodicSchedule {
 public:
  /// First deadline is `start + period`.
  PeriodicSchedule(Duration period, Timestamp start) noexcept : period_(period), next_(start + period) {}

  [[nodiscard]] Timestamp deadline() const noexcept { return next_; }
  [[nodiscard]] Duration period() const noexcept { return period_; }

  /// Called once after waking at `now` for deadline(). Advances to the next
  /// deadline strictly after `now`; if that skips periods it counts one
  /// overrun (the cycle that ran late) and the number of periods skipped.
  Tick wake(Timestamp now) noexcept {
    Tick t{next_, now - next_, 0};
    next_ += period_;
    if (now >= next_) {
      const auto missed = (now - next_) / period_ + 1;
      t.skipped = static_cast<std::uint64_t>(missed);
      next_ += period_ * missed;
      ++overruns_;
    }
    ++cycles_;
    return t;
  }

  [[nodiscard]] std::uint64_t overruns() const noexcept { return overruns_; }
  [[nodiscard]] std::uint64_t cycles() const noexcept { return cycles_; }

 private:
  Duration period_;
  Timestamp next_;
  std::uint64_t overruns_ = 0;
  std::uint64_t cycles_ = 0;
};

}  // namespace followd::core
