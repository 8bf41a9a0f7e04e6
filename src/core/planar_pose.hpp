// SPDX-License-Identifier: Apache-2.0
#pragma once
// The robot's pose in its odometry frame (the start pose: x ahead, y left,
// yaw counter-clockwise), dead-reckoned from its twist. One implementation
// for everything that remembers places in odometry (the sonars' clear space,
// the target's trail): the same twist moves them the same way.
#include <cmath>
#include <numbers>

namespace followd::core {

/// A point in the odometry frame, or in the robot's (x ahead, y left of the wheel axis).
struct PlanarPoint {
  double x_m = 0.0;
  double y_m = 0.0;
};

struct PlanarPose {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;  ///< in [-pi, pi]

  /// Moves by (v, w) for dt (forward speed, CCW yaw rate) with the midpoint
  /// heading over the step. A non-finite twist or a step that does not go
  /// forward in time moves nothing: one bad feedback sample must not put
  /// every remembered place at NaN for good.
  void advance(double v_m_s, double w_rad_s, double dt_s) noexcept {
    if (!std::isfinite(v_m_s) || !std::isfinite(w_rad_s) || !(dt_s > 0.0)) return;
    const double mid = yaw_rad + 0.5 * w_rad_s * dt_s;
    x_m += v_m_s * dt_s * std::cos(mid);
    y_m += v_m_s * dt_s * std::sin(mid);
    yaw_rad = std::remainder(yaw_rad + w_rad_s * dt_s, 2.0 * std::numbers::pi);
  }

  /// The point `forward_m` ahead of the wheel axis and `left_m` to its left, in odometry.
  [[nodiscard]] PlanarPoint to_odometry(double forward_m, double left_m) const noexcept {
    const double c = std::cos(yaw_rad);
    const double s = std::sin(yaw_rad);
    return {x_m + c * forward_m - s * left_m, y_m + s * forward_m + c * left_m};
  }
  /// The odometry point p in the robot's frame.
  [[nodiscard]] PlanarPoint to_robot(const PlanarPoint& p) const noexcept {
    const double dx = p.x_m - x_m;
    const double dy = p.y_m - y_m;
    const double c = std::cos(yaw_rad);
    const double s = std::sin(yaw_rad);
    return {c * dx + s * dy, -s * dx + c * dy};
  }
  [[nodiscard]] double distance_to(const PlanarPoint& p) const noexcept {
    return std::hypot(p.x_m - x_m, p.y_m - y_m);
  }
};

}  // namespace followd::core
