// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstddef>

#include "core/message.hpp"
#include "hal/lifecycle.hpp"

namespace followd::hal {

/// One or more ultrasonic sensors. measure() fires them (in sequence) and
/// blocks for at most one echo time-out per sensor; it runs on fl-range.
class RangeSensor : public Lifecycle {
 public:
  [[nodiscard]] virtual std::size_t sensor_count() const = 0;
  /// Measures sensor `index`. kOk with out.valid false: no echo (nothing in
  /// range). kUnavailable (out.valid false): the sensor is silent, no echo
  /// pulse at all (broken, unplugged): callers must treat that as unsafe.
  virtual Status measure(std::size_t index, core::RangeReading& out) = 0;
};

}  // namespace followd::hal
