// SPDX-License-Identifier: Apache-2.0
#pragma once
// IBVS interaction matrices reduced to the robot's two degrees of freedom
// (method.md 3.2, paper eq. 29-32) and a thresholded pseudo-inverse (eq. 33).
//
// Robot twist u = (v, w): forward speed, yaw rate counter-clockwise positive.
// The camera sits `a` ahead of the wheel axis, optical axis forward, x right,
// y down, so the camera twist is v_z = v, v_x = -a*w, w_y = -w. Composing the
// point interaction matrix (eq. 30) with that map gives, per point,
//   d/dt [x]   [ x/Z   1 + x^2 + a/Z ] [v]
//        [y] = [ y/Z   x*y           ] [w]
// (a static point; the target's own motion is what the PI law's integral absorbs).
#include <array>
#include <cmath>

#include <Eigen/Core>

#include "servo/camera.hpp"

namespace followd::servo {

/// Box corners in the order top-left, top-right, bottom-right, bottom-left.
using Corners = std::array<Normalized, 4>;
using CornerDepths = std::array<double, 4>;
using Jacobian8 = Eigen::Matrix<double, 8, 2>;  ///< rows x1, y1, ..., x4, y4
using Jacobian4 = Eigen::Matrix<double, 4, 2>;  ///< rows x1..x4 (close range: no y)

/// Full 2x6 point interaction matrix (eq. 30) on (v_x, v_y, v_z, w_x, w_y, w_z).
[[nodiscard]] Eigen::Matrix<double, 2, 6> point_interaction(Normalized n, double depth_m) noexcept;

/// Rows of one point reduced to (v, w) with the mounting offset `a` (header comment).
[[nodiscard]] Eigen::Matrix<double, 2, 2> robot_point_interaction(Normalized n, double depth_m,
                                                                  double mount_forward_m) noexcept;

/// 8x2 matrix J_p of the four corners (eq. 32, with the offset).
[[nodiscard]] Jacobian8 corner_interaction(const Corners& c, const CornerDepths& z,
                                           double mount_forward_m) noexcept;

/// 4x2 matrix of the corners' x rows only (close range: y of the box is clipped).
[[nodiscard]] Jacobian4 corner_x_interaction(const Corners& c, const CornerDepths& z,
                                             double mount_forward_m) noexcept;

template <int Rows>
struct PseudoInverse {
  Eigen::Matrix<double, 2, Rows> pinv = Eigen::Matrix<double, 2, Rows>::Zero();
  Eigen::Vector2d singular_values = Eigen::Vector2d::Zero();
  int rank = 0;                 ///< singular values above the threshold
  double condition = INFINITY;  ///< sigma_max / sigma_min (infinite when rank < 2)
};

/// Moore-Penrose pseudo-inverse via SVD; singular values below `sv_min`
/// (absolute) are treated as zero. For two columns one-sided Jacobi is exact
/// after a single rotation: rotate the columns until orthogonal, their norms
/// are the singular values. Fixed sizes: no heap allocation.
template <int Rows>
[[nodiscard]] PseudoInverse<Rows> pseudo_inverse(const Eigen::Matrix<double, Rows, 2>& j,
                                                 double sv_min) noexcept {
  PseudoInverse<Rows> out;
  const double alpha = j.col(0).squaredNorm();
  const double beta = j.col(1).squaredNorm();
  const double gamma = j.col(0).dot(j.col(1));
  double c = 1.0;
  double s = 0.0;
  if (gamma != 0.0) {
    const double zeta = (beta - alpha) / (2.0 * gamma);
    const double t = std::copysign(1.0, zeta) / (std::abs(zeta) + std::sqrt(1.0 + zeta * zeta));
    c = 1.0 / std::sqrt(1.0 + t * t);
    s = c * t;
  }
  // J * V = [b0 b1] with orthogonal columns, V = [[c, s], [-s, c]].
  Eigen::Matrix2d v;
  v << c, s, -s, c;
  const Eigen::Matrix<double, Rows, 2> b = j * v;
  Eigen::Vector2d sigma(b.col(0).norm(), b.col(1).norm());
  int order[2] = {0, 1};
  if (sigma(1) > sigma(0)) {
    order[0] = 1;
    order[1] = 0;
  }
  for (int k = 0; k < 2; ++k) {
    const int i = order[k];
    out.singular_values(k) = sigma(i);
    if (sigma(i) > sv_min) {
      ++out.rank;
      // V_i * sigma_i^-1 * U_i^T with U_i = b_i / sigma_i.
      out.pinv += v.col(i) * b.col(i).transpose() / (sigma(i) * sigma(i));
    }
  }
  if (out.rank == 2) out.condition = out.singular_values(0) / out.singular_values(1);
  return out;
}

}  // namespace followd::servo
