// SPDX-License-Identifier: Apache-2.0
#pragma once
// Geometry with units in the names. Image boxes are in pixels, 0-based,
// (x, y) the top-left corner: the convention of cv::Rect2d.
#include <algorithm>
#include <cmath>
#include <numbers>

namespace followd::core {

/// Angles: config files and logs speak degrees, the maths radians.
[[nodiscard]] constexpr double deg_to_rad(double deg) noexcept { return deg * (std::numbers::pi / 180.0); }
[[nodiscard]] constexpr double rad_to_deg(double rad) noexcept { return rad * (180.0 / std::numbers::pi); }

struct Point2 {
  double x_px = 0.0;
  double y_px = 0.0;
};

struct Box {
  double x_px = 0.0;  ///< left edge
  double y_px = 0.0;  ///< top edge
  double w_px = 0.0;
  double h_px = 0.0;

  [[nodiscard]] constexpr double right_px() const noexcept { return x_px + w_px; }
  [[nodiscard]] constexpr double bottom_px() const noexcept { return y_px + h_px; }
  [[nodiscard]] constexpr double area_px2() const noexcept { return w_px * h_px; }
  [[nodiscard]] constexpr Point2 center() const noexcept { return {x_px + 0.5 * w_px, y_px + 0.5 * h_px}; }
  /// Finite numbers and a positive size.
  [[nodiscard]] bool valid() const noexcept {
    return std::isfinite(x_px) && std::isfinite(y_px) && std::isfinite(w_px) && std::isfinite(h_px) &&
           w_px > 0.0 && h_px > 0.0;
  }
  [[nodiscard]] static constexpr Box from_center(Point2 c, double w_px, double h_px) noexcept {
    return {c.x_px - 0.5 * w_px, c.y_px - 0.5 * h_px, w_px, h_px};
  }
  friend constexpr bool operator==(const Box&, const Box&) = default;
};

/// The part of `a` that lies inside `b` (also: a box clipped to an image).
/// When they do not overlap the result has zero width or height, so it is not
/// valid(); its position is then meaningless.
[[nodiscard]] constexpr Box intersection(const Box& a, const Box& b) noexcept {
  const double x0 = std::max(a.x_px, b.x_px);
  const double y0 = std::max(a.y_px, b.y_px);
  const double x1 = std::min(a.right_px(), b.right_px());
  const double y1 = std::min(a.bottom_px(), b.bottom_px());
  return {x0, y0, std::max(x1 - x0, 0.0), std::max(y1 - y0, 0.0)};
}

/// Intersection over union; 0 when either box is empty or invalid.
[[nodiscard]] inline double iou(const Box& a, const Box& b) noexcept {
  if (!a.valid() || !b.valid()) return 0.0;
  const Box overlap = intersection(a, b);
  if (!overlap.valid()) return 0.0;
  const double inter = overlap.area_px2();
  return inter / (a.area_px2() + b.area_px2() - inter);
}

/// Distance between the centres of two boxes.
[[nodiscard]] inline double center_distance_px(const Box& a, const Box& b) noexcept {
  const Point2 ca = a.center();
  const Point2 cb = b.center();
  return std::hypot(ca.x_px - cb.x_px, ca.y_px - cb.y_px);
}

/// Robot body velocity: forward speed and yaw rate (counter-clockwise positive).
struct Twist {
  double linear_m_s = 0.0;
  double angular_rad_s = 0.0;
  friend constexpr bool operator==(const Twist&, const Twist&) = default;
};

/// Wheel angular velocities; positive drives the robot forward.
struct WheelCommand {
  double left_rad_s = 0.0;
  double right_rad_s = 0.0;
  friend constexpr bool operator==(const WheelCommand&, const WheelCommand&) = default;
};

}  // namespace followd::core
