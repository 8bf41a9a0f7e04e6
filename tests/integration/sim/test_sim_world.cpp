// SPDX-License-Identifier: Apache-2.0
// The simulator's world is only useful if it is the world the guider thinks
// it is: the renderer must project with the servo's camera model, ranges and
// walks must be where the scenario says.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "app/config.hpp"
#include "servo/camera.hpp"
#include "sim/devices.hpp"
#include "sim/plant.hpp"
#include "sim/renderer.hpp"
#include "sim/world.hpp"

namespace followd::sim {
namespace {

Scenario empty_scenario() {
  Scenario s;
  s.name = "test";
  s.camera.noise_sigma = 0.0;
  PersonSpec target;
  target.role = "target";
  target.waypoints = {{-50.0, 0.0, 0.5, 0.0}};  // far behind the camera: never drawn
  s.people = {target};
  return s;
}

/// Centroid (pixels) of where two renders differ.
cv::Point2d difference_centroid(const cv::Mat& a, const cv::Mat& b, int& count) {
  double sx = 0.0, sy = 0.0;
  count = 0;
  for (int v = 0; v < a.rows; ++v)
    for (int u = 0; u < a.cols; ++u)
      if (a.at<cv::Vec3b>(v, u) != b.at<cv::Vec3b>(v, u)) {
        sx += u;
        sy += v;
        ++count;
      }
  return count > 0 ? cv::Point2d(sx / count, sy / count) : cv::Point2d(-1, -1);
}

struct ProjectionCase {
  Pose2 robot;
  double mount_forward_m;
  Vec2 panel_center;  ///< a square panel facing the camera, 1.0 .. 1.6 m high (against the sky)
};

class RendererProjection : public ::testing::TestWithParam<ProjectionCase> {};

// The renderer draws a square panel parallel to the image plane; the centroid of its
// pixels is the image of the panel's centre. That image must be where the
// servo's camera model (servo::CameraModel::to_pixel) puts the centre, with
// the camera coordinates derived here independently of the renderer.
TEST_P(RendererProjection, rendered_panel_centre_matches_servo_camera_model) {
  const ProjectionCase c = GetParam();
  core::CameraParams cam;
  cam.mount_forward_m = c.mount_forward_m;
  cam.fx_px = 560.0, cam.fy_px = 550.0, cam.cx_px = 322.0, cam.cy_px = 236.0;  // not symmetric on purpose
  // Optical centre: mount_forward ahead of the wheel axis along the heading, at mount height.
  const double ch = std::cos(c.robot.yaw_rad), sh = std::sin(c.robot.yaw_rad);
  const double ox = c.robot.x_m + cam.mount_forward_m * ch, oy = c.robot.y_m + cam.mount_forward_m * sh;
  // The panel is parallel to the image plane (along the camera's right
  // axis), so its image is an exact rectangle whose centroid is the image of
  // its centre.
  const double dx = c.panel_center.x - ox, dy = c.panel_center.y - oy;
  const Vec2 across{sh * 0.3, -ch * 0.3};  // half width 0.3 m
  Scenario with = empty_scenario();
  with.walls.push_back({c.panel_center.x - across.x, c.panel_center.y - across.y, c.panel_center.x + across.x,
                        c.panel_center.y + across.y, 1.0, 1.6, "concrete"});
  const Scenario without = empty_scenario();
  // Measured at 4x resolution so pixel quantisation (up to 0.5 px of the
  // mask's bounds) shrinks to 0.125 px: K scaled by 4, with the principal
  // point moved so that pixel centres line up: u4 = 4 u + 1.5.
  constexpr double kSuper = 4.0;
  core::CameraParams fine = cam;
  fine.width_px = static_cast<int>(cam.width_px * kSuper),
  fine.height_px = static_cast<int>(cam.height_px * kSuper);
  fine.fx_px *= kSuper, fine.fy_px *= kSuper;
  fine.cx_px = kSuper * cam.cx_px + 0.5 * (kSuper - 1.0),
  fine.cy_px = kSuper * cam.cy_px + 0.5 * (kSuper - 1.0);
  const World w_with(with), w_without(without);
  Renderer r_with(w_with, fine), r_without(w_without, fine);
  cv::Mat a, b;
  r_with.render(c.robot, 0.0, a);
  r_without.render(c.robot, 0.0, b);
  int count = 0;
  const cv::Point2d fine_centroid = difference_centroid(a, b, count);
  ASSERT_GT(count, 500) << "the panel must be in view";
  const cv::Point2d centroid((fine_centroid.x - 0.5 * (kSuper - 1.0)) / kSuper,
                             (fine_centroid.y - 0.5 * (kSuper - 1.0)) / kSuper);
  // Camera frame (method.md 3.2): x right, y down, z along the heading.
  const double z = dx * ch + dy * sh;
  const double x = dx * sh - dy * ch;  // right = (sin yaw, -cos yaw)
  const double y = cam.mount_height_m - 1.3;
  const servo::CameraModel model(cam);
  const core::Point2 expected = model.to_pixel({x / z, y / z});
  EXPECT_NEAR(centroid.x, expected.x_px, 0.5);
  EXPECT_NEAR(centroid.y, expected.y_px, 0.5);
  // And the renderer's own projection function agrees with the model too.
  const auto p = project(cam, camera_pose(cam, c.robot), {c.panel_center.x, c.panel_center.y, 1.3});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x_px, expected.x_px, 1e-6);
  EXPECT_NEAR(p->y_px, expected.y_px, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Poses, RendererProjection,
                         ::testing::Values(ProjectionCase{{0.0, 0.0, 0.0}, 0.0, {5.0, 0.7}},
                                           ProjectionCase{{1.0, -0.5, 0.3}, 0.2, {6.0, 1.0}},
                                           ProjectionCase{{-2.0, 3.0, -2.5}, 0.1, {-6.0, 0.5}}));

// A wall 3 m ahead across the sensor's axis: every ray of the beam hits it,
// the central one first, at 3 m minus the sensor's mount offset.
TEST(Ultrasonic, ray_cast_finds_wall_ahead_at_its_distance) {
  Scenario s = empty_scenario();
  s.walls.push_back({3.0, -2.0, 3.0, 2.0, 0.0, 2.0, "brick"});
  hal::UltrasonicSensorParams front;
  front.forward_m = 0.2;
  const World w(s);
  DiffDrivePlant plant(s.robot, core::RobotParams{}, 1);
  const auto r = ultrasonic_truth(w, plant, front, 4.0, 0.0);
  ASSERT_TRUE(r);
  EXPECT_NEAR(*r, 2.8, 1e-9);
  s.robot.yaw_deg = 180.0;  // facing away: nothing within 4 m
  const World w2(s);
  DiffDrivePlant away(s.robot, core::RobotParams{}, 1);
  EXPECT_FALSE(ultrasonic_truth(w2, away, front, 4.0, 0.0));
}

// 0.5 m/s over a 5 m leg after a 2 s pause at the start: at t = 2 + 5 = 7 s
// the person is half-way (2.5 m), at 12 s at the end, and stays there.
TEST(PersonWalk, walks_waypoints_at_their_speed_after_pauses) {
  PersonSpec p;
  p.waypoints = {{0.0, 0.0, 0.5, 2.0}, {5.0, 0.0, 0.5, 0.0}};
  const PersonWalk walk(p);
  EXPECT_NEAR(walk.at(1.0).position.x, 0.0, 1e-9);
  EXPECT_NEAR(walk.at(7.0).position.x, 2.5, 1e-9);
  EXPECT_NEAR(walk.at(7.0).speed_m_s, 0.5, 1e-9);
  EXPECT_NEAR(walk.at(12.0).position.x, 5.0, 1e-9);
  EXPECT_NEAR(walk.at(20.0).position.x, 5.0, 1e-9);
  EXPECT_NEAR(walk.length_m(), 5.0, 1e-9);
}

// The stride ramps over PersonWalk::kGaitRamp_s (0.8 s) around the moment
// the walk starts (2 s) and stops (12 s): standing and walking well away
// from them, half-way through the ramp at them, never a jump of more than
// one sample (1/24 of the walk's stride) between two frames at 30 Hz.
// Before, the stride switched from 0 to the walk's in one frame.
TEST(PersonWalk, stride_ramps_up_and_down_over_the_ramp_time) {
  PersonSpec p;
  p.waypoints = {{0.0, 0.0, 0.5, 2.0}, {5.0, 0.0, 0.5, 0.0}};
  const PersonWalk walk(p);
  const double full = 0.5 / PersonWalk::kFullGait_m_s;
  const double half_ramp = 0.5 * PersonWalk::kGaitRamp_s;
  EXPECT_NEAR(walk.at(2.0 - half_ramp - 0.01).gait, 0.0, 1e-12);
  EXPECT_NEAR(walk.at(2.0).gait, 0.5 * full, 0.03);
  EXPECT_NEAR(walk.at(2.0 + half_ramp + 0.01).gait, full, 1e-12);
  EXPECT_NEAR(walk.at(12.0).gait, 0.5 * full, 0.03);
  EXPECT_NEAR(walk.at(12.0 + half_ramp + 0.01).gait, 0.0, 1e-12);
  double largest_step = 0.0;
  for (int k = 0; k < 30 * 14; ++k) {
    largest_step = std::max(largest_step, std::abs(walk.at((k + 1) / 30.0).gait - walk.at(k / 30.0).gait));
  }
  EXPECT_LE(largest_step, 2.0 * full / 24.0 + 1e-12);
  EXPECT_GT(largest_step, 0.0);
}

// A 90-degree left turn at (5, 0), reached at 10 s: the walking direction
// turns at once, the body over PersonWalk::kTurn_s (0.8 s) centred on the
// corner, at most 2/24 of the turn between two frames at 30 Hz. Before, the
// figure faced the new way from one frame to the next.
TEST(PersonWalk, body_turns_over_the_turn_time_at_a_corner) {
  PersonSpec p;
  p.waypoints = {{0.0, 0.0, 0.5, 0.0}, {5.0, 0.0, 0.5, 0.0}, {5.0, 5.0, 0.5, 0.0}};
  const PersonWalk walk(p);
  const double half_turn = 0.5 * PersonWalk::kTurn_s;
  const double quarter = 0.5 * std::numbers::pi;
  EXPECT_NEAR(walk.at(10.0 + 0.01).heading_rad, quarter, 1e-12);
  EXPECT_NEAR(walk.at(10.0 - half_turn - 0.01).facing_rad, 0.0, 1e-12);
  EXPECT_NEAR(walk.at(10.0).facing_rad, 0.5 * quarter, 0.07);
  EXPECT_NEAR(walk.at(10.0 + half_turn + 0.01).facing_rad, quarter, 1e-12);
  double largest_step = 0.0;
  for (int k = 0; k < 30 * 20; ++k) {
    largest_step =
        std::max(largest_step, std::abs(walk.at((k + 1) / 30.0).facing_rad - walk.at(k / 30.0).facing_rad));
  }
  EXPECT_LT(largest_step, 2.0 * quarter / 24.0 * 1.5);
  EXPECT_GT(largest_step, 0.0);
}

// A person walks along x from 4 m ahead to 4 m behind a robot standing at
// the origin (0.5 m/s), once blind and once with World::avoid_robot each
// 10 ms tick. Blind they walk through it (centre distance 0); avoiding, the
// robot is dead ahead, so they step to their right (+y, walking towards -x)
// at their walking
// speed until it is out of their way: robot radius 0.3 + body 0.22 + margin
// 0.3 = 0.82 m of lateral offset, reached 0.82 / 0.5 = 1.64 s after it came
// within the 2.5 m look-ahead (1.68 m before reaching it); past it they
// rejoin the path at 0.25 m/s.
TEST(PersonWalk, walking_person_sidesteps_a_robot_at_rest_and_rejoins_the_path) {
  Scenario s;
  PersonSpec p;
  p.role = "target";
  p.waypoints = {{4.0, 0.0, 0.5, 0.0}, {-4.0, 0.0, 0.5, 0.0}};
  s.people.push_back(p);
  World blind(s), avoiding(s);
  double blind_min = 1e9, avoid_min = 1e9, max_offset = 0.0;
  for (int i = 1; i <= 1600; ++i) {  // the 8 m walk takes 16 s
    const double t = i * 0.01;
    blind_min = std::min(blind_min, std::hypot(blind.person(0, t).position.x, blind.person(0, t).position.y));
    const Vec2 q = avoiding.person(0, t).position;
    avoid_min = std::min(avoid_min, std::hypot(q.x, q.y));
    max_offset = std::max(max_offset, q.y);
    EXPECT_GE(q.y, -1e-12) << t;  // only ever to the right of the path
    avoiding.avoid_robot(t, {0.0, 0.0});
  }
  EXPECT_LT(blind_min, 0.01);
  EXPECT_GE(avoid_min, 0.82 - 0.01);
  EXPECT_NEAR(max_offset, 0.82, 0.01);
  // Past the robot it is behind them: back on the path within 0.82 / 0.25 = 3.3 s.
  EXPECT_NEAR(avoiding.person(0, 16.0).position.y, 0.0, 1e-9);
  EXPECT_NEAR(avoiding.person(0, 16.0).position.x, -4.0, 1e-9);
}

// A person standing still does not step aside (a robot driven into them hits).
TEST(PersonWalk, standing_person_does_not_move_for_the_robot) {
  Scenario s;
  PersonSpec p;
  p.role = "target";
  p.waypoints = {{1.0, 0.0, 0.5, 0.0}};
  s.people.push_back(p);
  World w(s);
  for (int i = 1; i <= 300; ++i) w.avoid_robot(i * 0.01, {0.9, 0.0});
  EXPECT_NEAR(w.person(0, 3.0).position.x, 1.0, 1e-12);
  EXPECT_NEAR(w.person(0, 3.0).position.y, 0.0, 1e-12);
}

// Equal wheel commands of 0.5 / r rad/s without slip drive 0.5 m/s: after
// the motor lag has settled, 10 s cover 5 m minus what the lag lost
// (about tau * v = 0.08 * 0.5 = 0.04 m, plus the acceleration limit's share).
TEST(Plant, straight_command_drives_straight_at_commanded_speed) {
  RobotSimSpec spec;
  spec.slip_noise = 0.0;
  const core::RobotParams geo;
  DiffDrivePlant plant(spec, geo, 1);
  const double w = 0.5 / geo.wheel_radius_m;
  plant.command({w, w});
  for (int i = 0; i < 1000; ++i) plant.step(0.01);
  EXPECT_NEAR(plant.pose().x_m, 5.0 - 0.04, 0.01);
  EXPECT_NEAR(plant.pose().y_m, 0.0, 1e-9);
  EXPECT_NEAR(plant.body_twist().linear_m_s, 0.5, 1e-6);
}

// Every shipped scenario file passes the validating loader.
TEST(Scenarios, every_shipped_scenario_loads) {
  const std::filesystem::path dir = std::filesystem::path(FOLLOWD_SOURCE_DIR) / "tools/sim/scenarios";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".toml") continue;
    Scenario s;
    EXPECT_NO_THROW(s = load_scenario(e.path())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 9);
}

}  // namespace
}  // namespace followd::sim
