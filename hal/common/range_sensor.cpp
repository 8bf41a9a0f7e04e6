// SPDX-License-Identifier: Apache-2.0
#include "hal/range_sensor.hpp"

#include <algorithm>

namespace followd::hal {

Status RangeRoundRobin::cycle(RangeSensor& sensor, const Clock& clock,
                              std::span<core::RangeReading> readings) {
  const std::size_t n = std::min(sensor.sensor_count(), readings.size());
  if (n == 0) return Status::kInvalid;
  if (next_ >= n) next_ = 0;
  const std::size_t index = next_;
  next_ = (next_ + 1) % n;
  core::RangeReading r;
  const Status s = sensor.measure(index, r);
  if (s != Status::kOk) {
    r.valid = false;
    r.stamp = clock.now();
  }
  r.sensor = static_cast<std::uint8_t>(index);
  readings[index] = r;
  return s;
}

}  // namespace followd::hal
