// SPDX-License-Identifier: Apache-2.0
// Camera model, interaction matrix, pseudo-inverse, diff-drive maths, limiter.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/LU>

#include "servo/camera.hpp"
#include "servo/diff_drive.hpp"
#include "servo/interaction.hpp"
#include "servo/limiter.hpp"
#include "servo/testing/plant.hpp"

using namespace followd;
using namespace followd::servo;

namespace {

// Normalised pinhole projection of fixed world points from a robot pose.
std::array<Normalized, 4> project(const Pose2& pose, const core::CameraParams& cam,
                                  const std::array<Eigen::Vector3d, 4>& world,
                                  CornerDepths* depths = nullptr) {
  std::array<Normalized, 4> out{};
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector3d q = plant::to_camera(pose, cam, world[i]);
    out[i] = {q.x() / q.z(), q.y() / q.z()};
    if (depths) (*depths)[i] = q.z();
  }
  return out;
}

// Max |J u - ds/dt| where ds/dt is a central finite difference of the
// projection under the robot motion u for +-h seconds (exact arcs, eq. 28).
double max_fd_error(double mount_forward_m, double assumed_offset_m, core::Twist u) {
  core::CameraParams cam;
  cam.mount_forward_m = mount_forward_m;
  const Pose2 p0{0.3, -0.2, 0.15};
  plant::Person person{4.0, 1.0};
  const auto world = plant::person_corners(p0, cam, person);  // fixed points from here on
  CornerDepths z{};
  const Corners s0 = project(p0, cam, world, &z);
  const double h = 1e-5;
  const auto sp = project(integrate_odometry(p0, u, h), cam, world);
  const auto sm = project(integrate_odometry(p0, u, -h), cam, world);
  const Jacobian8 j = corner_interaction(s0, z, assumed_offset_m);
  const Eigen::Matrix<double, 8, 1> predicted = j * Eigen::Vector2d(u.linear_m_s, u.angular_rad_s);
  double worst = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    const double dx = (sp[i].x - sm[i].x) / (2.0 * h);
    const double dy = (sp[i].y - sm[i].y) / (2.0 * h);
    worst = std::max(worst, std::abs(dx - predicted(2 * static_cast<int>(i))));
    worst = std::max(worst, std::abs(dy - predicted(2 * static_cast<int>(i) + 1)));
  }
  return worst;
}

}  // namespace

TEST(InteractionMatrix, matches_finite_differences_without_offset) {
  EXPECT_LT(max_fd_error(0.0, 0.0, {1.0, 0.0}), 1e-6);
  EXPECT_LT(max_fd_error(0.0, 0.0, {0.0, 1.0}), 1e-6);
  EXPECT_LT(max_fd_error(0.0, 0.0, {0.7, -0.4}), 1e-6);
}

TEST(InteractionMatrix, matches_finite_differences_with_mounting_offset) {
  EXPECT_LT(max_fd_error(0.35, 0.35, {1.0, 0.0}), 1e-6);
  EXPECT_LT(max_fd_error(0.35, 0.35, {0.0, 1.0}), 1e-6);
  EXPECT_LT(max_fd_error(0.35, 0.35, {0.7, -0.4}), 1e-6);
}

TEST(InteractionMatrix, ignoring_the_offset_is_detectably_wrong) {
  // Yaw with a = 0.35 m moves the camera sideways at 0.35 m/s per rad/s: at
  // Z ~ 4 m that is ~0.09 in normalised x per second, far above 1e-6.
  EXPECT_GT(max_fd_error(0.35, 0.0, {0.0, 1.0}), 0.05);
}

TEST(InteractionMatrix, reduced_rows_are_columns_of_the_full_matrix_for_zero_offset) {
  // a = 0: v -> v_z column (x/Z, y/Z), w -> minus the w_y column.
  const Normalized n{0.2, -0.1};
  const auto l = point_interaction(n, 3.0);
  const auto r = robot_point_interaction(n, 3.0, 0.0);
  EXPECT_NEAR(r(0, 0), l(0, 2), 1e-15);
  EXPECT_NEAR(r(1, 0), l(1, 2), 1e-15);
  EXPECT_NEAR(r(0, 1), -l(0, 4), 1e-15);
  EXPECT_NEAR(r(1, 1), -l(1, 4), 1e-15);
}

TEST(PseudoInverse, is_a_left_inverse_of_a_full_rank_matrix) {
  core::CameraParams cam;
  const Pose2 p0{};
  const auto world = plant::person_corners(p0, cam, {3.0, 0.4});
  CornerDepths z{};
  const Corners s = project(p0, cam, world, &z);
  const Jacobian8 j = corner_interaction(s, z, 0.2);
  const auto pi = pseudo_inverse<8>(j, 1e-6);
  EXPECT_EQ(pi.rank, 2);
  EXPECT_TRUE((pi.pinv * j).isApprox(Eigen::Matrix2d::Identity(), 1e-12));
  // Moore-Penrose: J+ = (J^T J)^-1 J^T for full column rank.
  const Eigen::Matrix<double, 2, 8> ref = (j.transpose() * j).inverse() * j.transpose();
  EXPECT_TRUE(pi.pinv.isApprox(ref, 1e-10));
  EXPECT_GE(pi.condition, 1.0);
  EXPECT_GE(pi.singular_values(0), pi.singular_values(1));
}

TEST(PseudoInverse, drops_singular_values_below_the_threshold) {
  // Two parallel columns: rank 1, condition infinite; the pseudo-inverse is
  // still the minimum-norm solution (J+ J J+ = J+).
  Jacobian4 j;
  j << 1, 2, 2, 4, 3, 6, 4, 8;
  const auto pi = pseudo_inverse<4>(j, 1e-9);
  EXPECT_EQ(pi.rank, 1);
  EXPECT_TRUE(std::isinf(pi.condition));
  EXPECT_TRUE((pi.pinv * j * pi.pinv).isApprox(pi.pinv, 1e-12));
  Jacobian4 zero = Jacobian4::Zero();
  EXPECT_EQ(pseudo_inverse<4>(zero, 1e-9).rank, 0);
}

TEST(CameraModel, undistort_inverts_distortion_across_the_image) {
  core::CameraParams p;
  p.k1 = -0.28;
  p.k2 = 0.09;
  p.p1 = 0.001;
  p.p2 = -0.0005;
  const CameraModel cam(p);
  for (double u = 0.0; u <= 640.0; u += 80.0) {
    for (double v = 0.0; v <= 480.0; v += 80.0) {
      const Normalized n = cam.normalize({u, v});
      const core::Point2 back = cam.to_pixel(n);
      EXPECT_NEAR(back.x_px, u, 1e-6) << u << "," << v;
      EXPECT_NEAR(back.y_px, v, 1e-6) << u << "," << v;
    }
  }
}

TEST(CameraModel, without_distortion_normalises_by_intrinsics) {
  core::CameraParams p;  // c = (319.5, 239.5)
  p.fx_px = p.fy_px = 554.0;
  const Normalized n = CameraModel(p).normalize({319.5 + 55.4, 239.5 - 110.8});
  EXPECT_NEAR(n.x, 0.1, 1e-12);
  EXPECT_NEAR(n.y, -0.2, 1e-12);
}

TEST(DiffDrive, wheels_and_twist_round_trip_eq28) {
  const core::RobotParams r;  // b = 0.40, r = 0.085
  const core::WheelCommand w = wheels_from_twist({0.5, 1.0}, r);
  // w_R = (0.5 + 1.0 * 0.2) / 0.085, w_L = (0.5 - 0.2) / 0.085.
  EXPECT_NEAR(w.right_rad_s, 0.7 / 0.085, 1e-12);
  EXPECT_NEAR(w.left_rad_s, 0.3 / 0.085, 1e-12);
  const core::Twist t = twist_from_wheels(w, r);
  EXPECT_NEAR(t.linear_m_s, 0.5, 1e-12);
  EXPECT_NEAR(t.angular_rad_s, 1.0, 1e-12);
}

TEST(DiffDrive, saturation_scales_both_wheels_and_keeps_curvature) {
  const core::RobotParams r;
  const core::WheelCommand w = wheels_from_twist({1.5, 1.5}, r);  // right (1.5+0.3)/0.085 = 21.2
  const core::WheelCommand s = saturate_wheels(w, 15.0);
  EXPECT_NEAR(std::max(std::abs(s.left_rad_s), std::abs(s.right_rad_s)), 15.0, 1e-12);
  const core::Twist t = twist_from_wheels(s, r);
  EXPECT_NEAR(t.angular_rad_s / t.linear_m_s, 1.0, 1e-12);  // curvature w/v unchanged
  EXPECT_EQ(saturate_wheels(wheels_from_twist({0.2, 0.1}, r), 15.0), wheels_from_twist({0.2, 0.1}, r));
}

TEST(DiffDrive, odometry_integrates_arcs_exactly) {
  // A full circle at v = 1, w = 0.5 (radius 2) returns to the start; half a
  // circle from the origin heading +x ends at (0, 4) heading -x.
  Pose2 p{};
  const double period = 2.0 * M_PI / 0.5;
  for (int i = 0; i < 1000; ++i) p = integrate_odometry(p, {1.0, 0.5}, period / 1000.0);
  EXPECT_NEAR(p.x_m, 0.0, 1e-9);
  EXPECT_NEAR(p.y_m, 0.0, 1e-9);
  const Pose2 half = integrate_odometry({}, {1.0, 0.5}, period / 2.0);
  EXPECT_NEAR(half.x_m, 0.0, 1e-9);
  EXPECT_NEAR(half.y_m, 4.0, 1e-9);
  EXPECT_NEAR(half.yaw_rad, M_PI, 1e-12);
  const Pose2 line = integrate_odometry({1.0, 1.0, M_PI / 2}, {2.0, 0.0}, 0.5);
  EXPECT_NEAR(line.x_m, 1.0, 1e-12);
  EXPECT_NEAR(line.y_m, 2.0, 1e-12);
}

TEST(AxisLimiter, respects_accel_jerk_and_settles_without_overshoot) {
  const AxisLimits lim{1.5, 1.0, 1.5, 5.0, 3.0};
  AxisLimiter l;
  const double dt = 0.01;
  double prev = 0.0, prev_rate = 0.0, peak = 0.0;
  for (int i = 0; i < 400; ++i) {
    const double v = l.step(1.2, lim, dt, false);
    const double rate = (v - prev) / dt;
    EXPECT_LE(std::abs(rate), 1.0 + 1e-9);
    EXPECT_LE(std::abs(rate - prev_rate) / dt, 5.0 + 1e-6);
    peak = std::max(peak, v);
    prev = v;
    prev_rate = rate;
  }
  EXPECT_NEAR(prev, 1.2, 1e-9);
  EXPECT_LE(peak, 1.2 + 1e-9);
}

TEST(AxisLimiter, emergency_brakes_at_the_emergency_rate) {
  const AxisLimits lim{1.5, 1.0, 1.5, 5.0, 3.0};
  AxisLimiter l;
  l.reset(1.2);
  const double v = l.step(0.0, lim, 0.01, true);
  EXPECT_NEAR(v, 1.2 - 0.03, 1e-12);  // 3 m/s^2 * 10 ms, no jerk ramp
}
