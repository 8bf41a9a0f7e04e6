// SPDX-License-Identifier: Apache-2.0
#include "servo/limiter.hpp"

#include <algorithm>
#include <cmath>

namespace followd::servo {

double AxisLimiter::step(double target, const AxisLimits& lim, double dt_s, bool emergency) noexcept {
  target = std::clamp(target, -lim.max, lim.max);
  const double err = target - value_;
  if (emergency) {
    // Straight to the target at the emergency rate; the jerk limit is waived
    // because stopping distance matters more than comfort here.
    const double step = std::clamp(err, -lim.emergency * dt_s, lim.emergency * dt_s);
    value_ += step;
    rate_ = step / dt_s;
    return value_;
  }
  // Growing |value| (same sign, or starting from zero) is limited by accel,
  // shrinking by decel.
  const bool growing = value_ == 0.0 || (value_ > 0.0) == (err > 0.0);
  const double rate_max = growing ? lim.accel : lim.decel;
  // Desired rate: reach the target this step, but no faster than a rate the
  // jerk limit can bring back to zero on arrival, so the value settles
  // without overshooting: ramping a rate `a` down in steps of j*dt covers
  // a^2/(2j) + a*dt/2, solved for a. Planning with 80 % of the jerk leaves
  // the discrete ramp-down room to arrive exactly (no overshoot, no reverse).
  const double reach = std::abs(err) / dt_s;
  const double half = 0.5 * dt_s;
  const double jerk_plan = 0.8 * lim.jerk;
  const double settle = jerk_plan * (std::sqrt(half * half + 2.0 * std::abs(err) / jerk_plan) - half);
  const double desired = std::copysign(std::min({reach, settle, rate_max}), err);
  rate_ = std::clamp(desired, rate_ - lim.jerk * dt_s, rate_ + lim.jerk * dt_s);
  rate_ = std::clamp(rate_, -std::max(lim.accel, lim.decel), std::max(lim.accel, lim.decel));
  value_ = std::clamp(value_ + rate_ * dt_s, -lim.max, lim.max);
  return value_;
}

void AxisLimiter::override_value(double value, double dt_s) noexcept {
  rate_ += (value - value_) / dt_s;
  value_ = value;
}

}  // namespace followd::servo
