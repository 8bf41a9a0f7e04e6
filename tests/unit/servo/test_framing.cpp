// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include "servo/framing.hpp"

namespace followd::servo {
namespace {

core::CameraParams camera_with_focal(double f_px) {
  core::CameraParams c;  // 640x480, principal point (319.5, 239.5), level at 0.9 m
  c.fx_px = c.fy_px = f_px;
  return c;
}

ServoParams set_point(double distance_m) {
  ServoParams s;
  s.follow_distance_m = distance_m;
  s.person_height_m = 1.7;
  return s;
}

TEST(Framing, desired_box_is_the_pinhole_projection_of_the_person_at_the_set_point) {
  const core::CameraParams cam = camera_with_focal(554.0);
  const Controller ctl(set_point(2.0), cam, core::RobotParams{});
  const core::Box b = desired_box_px(ctl, cam);
  // Feet 0.9 m below the optical centre at 2 m: y = 239.5 + 554 * 0.9 / 2 = 488.8;
  // head 0.8 m above: y = 239.5 - 554 * 0.8 / 2 = 17.9.
  EXPECT_NEAR(b.bottom_px(), 488.8, 0.1);
  EXPECT_NEAR(b.y_px, 17.9, 0.1);
}

TEST(Framing, set_point_whose_feet_fall_below_the_image_is_reported_with_the_remedies) {
  const core::CameraParams cam = camera_with_focal(554.0);
  const std::string problem = framing_problem(Controller(set_point(2.0), cam, core::RobotParams{}), cam);
  ASSERT_FALSE(problem.empty());
  EXPECT_NE(problem.find("servo.follow_distance_m"), std::string::npos) << problem;
  EXPECT_NE(problem.find("camera.fy_px 554"), std::string::npos) << problem;
  // The feet overshoot the bottom edge by (488.8 - 239.5) / (480 - 239.5) = 1.0366:
  // fy <= 554 / 1.0366 = 534.4, or a distance >= 2 * 1.0366 = 2.07 m.
  EXPECT_NE(problem.find("<= 534"), std::string::npos) << problem;
  EXPECT_NE(problem.find(">= 2.07"), std::string::npos) << problem;
}

TEST(Framing, set_point_inside_the_image_is_not_reported) {
  // fy 450 at 2 m: feet at 239.5 + 450 * 0.45 = 442 px, head at 59.5 px.
  const core::CameraParams wide = camera_with_focal(450.0);
  EXPECT_EQ(framing_problem(Controller(set_point(2.0), wide, core::RobotParams{}), wide), "");
  // The default lens framed from further away: 554 * 0.9 / 2.5 = 199 px below centre.
  const core::CameraParams cam = camera_with_focal(554.0);
  EXPECT_EQ(framing_problem(Controller(set_point(2.5), cam, core::RobotParams{}), cam), "");
}

TEST(Framing, principal_point_on_the_image_edge_gives_no_numeric_remedy) {
  // cy 0: the image ends at the optical axis, so the feet (below it) are out
  // at any focal length or distance; scaling cannot help, and the message
  // must not print "fy <= 0" or "distance >= inf".
  core::CameraParams cam = camera_with_focal(450.0);
  cam.cy_px = 0.0;
  const std::string problem = framing_problem(Controller(set_point(2.0), cam, core::RobotParams{}), cam);
  ASSERT_FALSE(problem.empty());
  EXPECT_NE(problem.find("principal point"), std::string::npos) << problem;
  EXPECT_EQ(problem.find("inf"), std::string::npos) << problem;
  EXPECT_EQ(problem.find("<= 0"), std::string::npos) << problem;
}

TEST(Framing, default_camera_frames_the_default_set_point) {
  // The defaults (config/followd.toml is generated from them): fy 450, level
  // at 0.9 m, a 1.7 m person at 2 m: feet at 239.5 + 450 * 0.9 / 2 = 442.0 px,
  // head at 239.5 - 450 * 0.8 / 2 = 59.5 px, both inside the 480 px image.
  const core::CameraParams cam;
  const ServoParams servo;
  const Controller ctl(servo, cam, core::RobotParams{});
  EXPECT_EQ(framing_problem(ctl, cam), "");
  const core::Box b = desired_box_px(ctl, cam);
  EXPECT_NEAR(b.bottom_px(), 239.5 + cam.fy_px * cam.mount_height_m / servo.follow_distance_m, 0.1);
}

}  // namespace
}  // namespace followd::servo
