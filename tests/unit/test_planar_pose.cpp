// SPDX-License-Identifier: Apache-2.0
// The odometry pose (core/planar_pose.hpp) the clear space and the trail share.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "core/planar_pose.hpp"

using namespace followd::core;

TEST(PlanarPose, advances_with_the_midpoint_heading) {
  PlanarPose p;
  p.advance(1.0, 0.0, 1.0);  // 1 m ahead
  EXPECT_NEAR(p.x_m, 1.0, 1e-12);
  EXPECT_NEAR(p.y_m, 0.0, 1e-12);
  // A quarter turn left while driving 1 m: the chord at the midpoint heading (45 deg).
  p.advance(1.0, 0.5 * std::numbers::pi, 1.0);
  EXPECT_NEAR(p.x_m, 1.0 + std::cos(0.25 * std::numbers::pi), 1e-12);
  EXPECT_NEAR(p.y_m, std::sin(0.25 * std::numbers::pi), 1e-12);
  EXPECT_NEAR(p.yaw_rad, 0.5 * std::numbers::pi, 1e-12);
  // The yaw stays wrapped to [-pi, pi].
  p.advance(0.0, std::numbers::pi, 1.0);
  EXPECT_NEAR(p.yaw_rad, -0.5 * std::numbers::pi, 1e-12);
}

TEST(PlanarPose, a_non_finite_twist_or_a_step_not_forward_in_time_moves_nothing) {
  PlanarPose p;
  p.advance(0.5, 0.2, 1.0);
  const PlanarPose before = p;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  p.advance(nan, 0.0, 0.01);
  p.advance(0.3, nan, 0.01);
  p.advance(inf, 0.0, 0.01);
  p.advance(0.3, -inf, 0.01);
  p.advance(0.3, 0.1, 0.0);
  p.advance(0.3, 0.1, -0.01);
  p.advance(0.3, 0.1, nan);
  EXPECT_EQ(p.x_m, before.x_m);
  EXPECT_EQ(p.y_m, before.y_m);
  EXPECT_EQ(p.yaw_rad, before.yaw_rad);
  p.advance(0.3, 0.0, 0.01);  // and a good step after them still moves it
  EXPECT_GT(p.distance_to({before.x_m, before.y_m}), 0.0029);
}

TEST(PlanarPose, robot_and_odometry_frames_are_inverse) {
  PlanarPose p{1.0, 2.0, 0.5 * std::numbers::pi};  // at (1, 2) facing +y
  const PlanarPoint o = p.to_odometry(1.0, 0.5);   // 1 m ahead, 0.5 m left: (0.5, 3)
  EXPECT_NEAR(o.x_m, 0.5, 1e-12);
  EXPECT_NEAR(o.y_m, 3.0, 1e-12);
  const PlanarPoint r = p.to_robot(o);
  EXPECT_NEAR(r.x_m, 1.0, 1e-12);
  EXPECT_NEAR(r.y_m, 0.5, 1e-12);
  EXPECT_NEAR(p.distance_to(o), std::hypot(1.0, 0.5), 1e-12);
}
