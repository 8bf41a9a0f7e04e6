// SPDX-License-Identifier: Apache-2.0
#include "servo/interaction.hpp"

namespace followd::servo {

Eigen::Matrix<double, 2, 6> point_interaction(Normalized n, double depth_m) noexcept {
  const double x = n.x;
  const double y = n.y;
  const double iz = 1.0 / depth_m;
  Eigen::Matrix<double, 2, 6> l;
  l << -iz, 0.0, x * iz, x * y, -(1.0 + x * x), y,  //
      0.0, -iz, y * iz, 1.0 + y * y, -x * y, -x;
  return l;
}

Eigen::Matrix<double, 2, 2> robot_point_interaction(Normalized n, double depth_m,
                                                    double mount_forward_m) noexcept {
  // Camera twist from robot twist (v, w): rows (v_x, v_y, v_z, w_x, w_y, w_z).
  Eigen::Matrix<double, 6, 2> camera_from_robot = Eigen::Matrix<double, 6, 2>::Zero();
  camera_from_robot(0, 1) = -mount_forward_m;  // v_x = -a*w: yaw swings the camera sideways
  camera_from_robot(2, 0) = 1.0;               // v_z = v
  camera_from_robot(4, 1) = -1.0;              // w_y = -w (y points down)
  return point_interaction(n, depth_m) * camera_from_robot;
}

Jacobian8 corner_interaction(const Corners& c, const CornerDepths& z, double mount_forward_m) noexcept {
  Jacobian8 j;
  for (int i = 0; i < 4; ++i) {
    const auto k = static_cast<std::size_t>(i);
    j.block<2, 2>(2 * i, 0) = robot_point_interaction(c[k], z[k], mount_forward_m);
  }
  return j;
}

Jacobian4 corner_x_interaction(const Corners& c, const CornerDepths& z, double mount_forward_m) noexcept {
  Jacobian4 j;
  for (int i = 0; i < 4; ++i) {
    const auto k = static_cast<std::size_t>(i);
    j.row(i) = robot_point_interaction(c[k], z[k], mount_forward_m).row(0);
  }
  return j;
}

}  // namespace followd::servo
