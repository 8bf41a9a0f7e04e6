// SPDX-License-Identifier: Apache-2.0
#pragma once
// Command shaping of one axis (v or w): magnitude, acceleration (speeding up),
// deceleration (slowing toward zero) and jerk limits, plus an emergency mode
// that brakes at a stronger deceleration without the jerk limit.
namespace followd::servo {

struct AxisLimits {
  double max = 0.0;        ///< |value| limit
  double accel = 0.0;      ///< |rate| limit while |value| grows
  double decel = 0.0;      ///< |rate| limit while |value| shrinks
  double jerk = 0.0;       ///< |d rate / dt| limit (normal mode)
  double emergency = 0.0;  ///< |rate| limit in emergency mode (toward zero)
};

class AxisLimiter {
 public:
  /// Moves toward `target` within the limits over `dt_s` and returns the new value.
  double step(double target, const AxisLimits& lim, double dt_s, bool emergency) noexcept;
  /// Restarts from `value` with zero rate (smooth restart from measured speed).
  void reset(double value = 0.0) noexcept {
    value_ = value;
    rate_ = 0.0;
  }
  /// Overrides the value (wheel saturation scaled it) keeping the rate consistent.
  void override_value(double value, double dt_s) noexcept;
  [[nodiscard]] double value() const noexcept { return value_; }
  [[nodiscard]] double rate() const noexcept { return rate_; }

 private:
  double value_ = 0.0;
  double rate_ = 0.0;
};

}  // namespace followd::servo
