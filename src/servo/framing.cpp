// SPDX-License-Identifier: Apache-2.0
#include "servo/framing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "servo/camera.hpp"

namespace followd::servo {

core::Box desired_box_px(const Controller& controller, const core::CameraParams& camera) {
  const CameraModel model(camera);
  const Corners& c = controller.desired_corners();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double left = kInf, right = -kInf, top = kInf, bottom = -kInf;
  for (const Normalized& n : c) {
    const core::Point2 p = model.to_pixel(n);
    left = std::min(left, p.x_px);
    right = std::max(right, p.x_px);
    top = std::min(top, p.y_px);
    bottom = std::max(bottom, p.y_px);
  }
  return {left, top, right - left, bottom - top};
}

std::string framing_problem(const Controller& controller, const core::CameraParams& camera) {
  const core::Box box = desired_box_px(controller, camera);
  const double width = static_cast<double>(camera.width_px);
  const double height = static_cast<double>(camera.height_px);
  if (box.x_px >= 0.0 && box.y_px >= 0.0 && box.right_px() <= width && box.bottom_px() <= height) return {};
  // Pinhole scaling: every corner's offset from the principal point grows
  // with fy (and fx) and shrinks with the distance, so the factor by which
  // the worst corner overshoots its image edge gives both remedies. A
  // principal point on (or beyond) an edge the box crosses cannot be fixed
  // by scaling: infinite factor, no numeric remedy.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const auto overshoot = [](double edge_offset, double corner_offset) {
    if (corner_offset <= 0.0) return 0.0;
    return edge_offset <= 0.0 ? kInf : corner_offset / edge_offset;
  };
  const double factor = std::max({overshoot(camera.cx_px, camera.cx_px - box.x_px),
                                  overshoot(width - camera.cx_px, box.right_px() - camera.cx_px),
                                  overshoot(camera.cy_px, camera.cy_px - box.y_px),
                                  overshoot(height - camera.cy_px, box.bottom_px() - camera.cy_px)});
  const ServoParams& p = controller.params();
  const std::string remedy =
      std::isfinite(factor)
          ? fmt::format("use a wider lens (fx_px, fy_px <= {:.0f}) or servo.follow_distance_m >= {:.2f}",
                        std::floor(std::min(camera.fx_px, camera.fy_px) / factor),
                        p.follow_distance_m * factor)
          : std::string(
                "the principal point (camera.cx_px, camera.cy_px) lies on an image edge the box "
                "crosses: check the calibration");
  return fmt::format(
      "servo.follow_distance_m = {:.2f} with servo.person_height_m = {:.2f}: the desired box spans "
      "x {:.1f}..{:.1f}, y {:.1f}..{:.1f} px, outside the {}x{} image (camera.fx_px {:.0f}, "
      "camera.fy_px {:.0f}, camera.mount_height_m {:.2f}): the person cannot be seen whole at the "
      "set point, the tracked box is clipped and the box depth biased; {}",
      p.follow_distance_m, p.person_height_m, box.x_px, box.right_px(), box.y_px, box.bottom_px(),
      camera.width_px, camera.height_px, camera.fx_px, camera.fy_px, camera.mount_height_m, remedy);
}

}  // namespace followd::servo
