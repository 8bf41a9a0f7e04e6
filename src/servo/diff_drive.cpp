// SPDX-License-Identifier: Apache-2.0
#include "servo/diff_drive.hpp"

#include <algorithm>
#include <cmath>

namespace followd::servo {

core::WheelCommand wheels_from_twist(core::Twist t, const core::RobotParams& r) noexcept {
  const double half = 0.5 * t.angular_rad_s * r.track_width_m;
  return {(t.linear_m_s - half) / r.wheel_radius_m, (t.linear_m_s + half) / r.wheel_radius_m};
}

core::Twist twist_from_wheels(core::WheelCommand w, const core::RobotParams& r) noexcept {
  return {0.5 * r.wheel_radius_m * (w.right_rad_s + w.left_rad_s),
          r.wheel_radius_m * (w.right_rad_s - w.left_rad_s) / r.track_width_m};
}

core::WheelCommand saturate_wheels(core::WheelCommand w, double max_wheel_rad_s) noexcept {
  const double peak = std::max(std::abs(w.left_rad_s), std::abs(w.right_rad_s));
  if (peak <= max_wheel_rad_s) return w;
  const double s = max_wheel_rad_s / peak;
  return {w.left_rad_s * s, w.right_rad_s * s};
}

Pose2 integrate_odometry(Pose2 p, core::Twist t, double dt_s) noexcept {
  const double dyaw = t.angular_rad_s * dt_s;
  double forward = t.linear_m_s * dt_s;
  double lateral = 0.0;
  if (std::abs(dyaw) > 1e-9) {
    // Chord of the arc of radius v/w, in the start frame.
    const double radius = t.linear_m_s / t.angular_rad_s;
    forward = radius * std::sin(dyaw);
    lateral = radius * (1.0 - std::cos(dyaw));
  }
  const double c = std::cos(p.yaw_rad);
  const double s = std::sin(p.yaw_rad);
  return {p.x_m + c * forward - s * lateral, p.y_m + s * forward + c * lateral, p.yaw_rad + dyaw};
}

}  // namespace followd::servo
