// SPDX-License-Identifier: Apache-2.0
#pragma once
// Differential-drive kinematics (method.md 3.1, paper eq. 28):
//   x' = v cos(theta), y' = v sin(theta), theta' = w,
//   w_R = (v + w*b/2) / r, w_L = (v - w*b/2) / r.
#include "core/camera_model.hpp"
#include "core/geometry.hpp"

namespace followd::servo {

/// Planar pose in the world frame {W}: position of the wheel-axis centre, heading.
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

[[nodiscard]] core::WheelCommand wheels_from_twist(core::Twist t, const core::RobotParams& r) noexcept;
[[nodiscard]] core::Twist twist_from_wheels(core::WheelCommand w, const core::RobotParams& r) noexcept;

/// Scales both wheels by one factor so neither exceeds `max_wheel_rad_s`: the
/// path curvature w/v is kept (clipping one wheel alone would change it).
[[nodiscard]] core::WheelCommand saturate_wheels(core::WheelCommand w, double max_wheel_rad_s) noexcept;

/// Exact integration of eq. 28 over `dt_s` at a constant twist (arc, or a
/// straight line when w is ~0). Used for odometry and by the test plant.
[[nodiscard]] Pose2 integrate_odometry(Pose2 p, core::Twist t, double dt_s) noexcept;

}  // namespace followd::servo
