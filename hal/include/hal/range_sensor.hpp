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
  /// Measures sensor `index`; out.valid is false when there was no echo.
  virtual Status measure(std::size_t index, core::RangeReading& out) = 0;
};

}  // namespace followd::hal
