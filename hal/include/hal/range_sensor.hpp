// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstddef>
#include <span>

#include "core/message.hpp"
#include "hal/clock.hpp"
#include "hal/lifecycle.hpp"

namespace followd::hal {

/// One or more ultrasonic sensors. measure() fires one ping of one sensor
/// and blocks for at most one echo time-out; it runs on fl-range. (The
/// simulated sensors answer at once, with a median of fresh pings.)
class RangeSensor : public Lifecycle {
 public:
  /// Known before configure() (the pipeline sizes fl-range by it).
  [[nodiscard]] virtual std::size_t sensor_count() const = 0;
  /// Fires one ping of sensor `index`; the reading is the median of that
  /// sensor's last median_samples pings (hal::PingWindow), stamped with this
  /// ping's trigger time (GPIO backend). kOk with out.valid false: no echo (nothing in
  /// range). kUnavailable (out.valid false): the sensor is silent, no echo
  /// pulse at all (broken, unplugged): callers must treat that as unsafe.
  virtual Status measure(std::size_t index, core::RangeReading& out) = 0;
};

/// fl-range's schedule: each cycle measures the next sensor in turn (one
/// ping), so every sensor's reading is replaced once per round of
/// sensor_count() cycles, whatever the number of sensors and pings in the
/// median (hal::range_timing has the arithmetic). Firing every sensor
/// median_samples times per cycle made a round of three silent sensors
/// 0.43 s, longer than the servo's range_fresh_s.
class RangeRoundRobin {
 public:
  /// Measures the next sensor into readings[its index] (readings.size() >=
  /// sensor_count()), stamped `clock.now()` and invalid when measure()
  /// fails. Returns measure()'s status.
  Status cycle(RangeSensor& sensor, const Clock& clock, std::span<core::RangeReading> readings);
  /// The sensor the next cycle measures.
  [[nodiscard]] std::size_t next() const noexcept { return next_; }

 private:
  std::size_t next_ = 0;
};

}  // namespace followd::hal
