// SPDX-License-Identifier: Apache-2.0
// sim::Metrics on scripted inputs: the counts the closed-loop tests assert
// on (collisions, distractor frames, lost/recovered, band) do count what they
// claim, so a scenario assertion on them can fail.
#include <gtest/gtest.h>

#include "core/camera_model.hpp"
#include "sim/metrics.hpp"
#include "sim/plant.hpp"
#include "sim/world.hpp"

namespace followd::sim {
namespace {

guider::VisionOutput following(const core::Box& box) {
  guider::VisionOutput v;
  v.state = guider::State::kFollow;
  v.measurement.state = core::TargetState::kTracking;
  v.measurement.box = box;
  return v;
}

guider::VisionOutput lost() {
  guider::VisionOutput v;
  v.state = guider::State::kLost;
  return v;
}

/// One person walking `waypoints`; the plant (no slip) driven straight along
/// x at `speed` for `seconds`, the people's avoidance running every 10 ms
/// tick. Returns the metrics JSON; `end_x` gets the plant's final x.
nlohmann::json drive_at_person(const std::vector<Waypoint>& waypoints, double speed, double seconds,
                               double& end_x) {
  Scenario sc;
  PersonSpec p;
  p.role = "target";
  p.waypoints = waypoints;
  sc.people.push_back(p);
  sc.robot.slip_noise = 0.0;
  World world(sc);
  const core::RobotParams geometry;
  DiffDrivePlant plant(sc.robot, geometry, 1);
  const double wheel = speed / geometry.wheel_radius_m;
  plant.command({wheel, wheel});
  Metrics m(2.0, 0.5);
  const double dt = 0.01;
  for (int i = 1; i <= static_cast<int>(seconds / dt); ++i) {
    const double t = i * dt;
    plant.advance_to(t);
    const Vec2 xy{plant.pose().x_m, plant.pose().y_m};
    m.tick(plant.pose(), xy, world.person(0, t).position, world.obstacle_clearance_m(xy),
           world.people_clearance_m(xy, t), speed, dt);
    world.avoid_robot(t, xy);
  }
  end_x = plant.pose().x_m;
  return m.json(seconds, 1.0);
}

TEST(SimMetrics, robot_driven_into_a_standing_person_counts_one_collision) {
  // A person stands 2 m ahead; the plant is driven straight at 0.5 m/s for
  // 10 s (5 m): through the person and out the other side, one contact. The
  // people's avoidance runs: a standing person does not step aside.
  double end_x = 0.0;
  const nlohmann::json j = drive_at_person({{2.0, 0.0, 0.35, 0.0}}, 0.5, 10.0, end_x);
  ASSERT_GT(end_x, 3.0);  // it did drive through
  EXPECT_EQ(j["collisions"].get<int>(), 1);
  EXPECT_EQ(j["collisions_at_rest"].get<int>(), 0);  // driven at 0.5 m/s
  EXPECT_LT(j["min_clearance_people_m"].get<double>(), kCollision_m);
}

TEST(SimMetrics, person_walking_into_a_robot_at_rest_is_a_collision_at_rest) {
  // The robot stands at the origin; a person walks from 3 m ahead to 3 m
  // behind along x at 0.5 m/s: one contact, the robot not moving. (Without
  // World::avoid_robot: the person walks the waypoints blind, as a person
  // who cannot step aside would; the metric must count it.)
  Scenario sc;
  PersonSpec p;
  p.role = "target";
  p.waypoints = {{3.0, 0.0, 0.5, 0.0}, {-3.0, 0.0, 0.5, 0.0}};
  sc.people.push_back(p);
  const World world(sc);
  Metrics m(2.0, 0.5);
  for (int i = 1; i <= 1400; ++i) {  // 14 s: the 6 m walk takes 12 s
    const double t = i * 0.01;
    m.tick({}, {0, 0}, world.person(0, t).position, world.obstacle_clearance_m({0, 0}),
           world.people_clearance_m({0, 0}, t), 0.0, 0.01);
  }
  const nlohmann::json j = m.json(14.0, 1.0);
  EXPECT_EQ(j["collisions"].get<int>(), 1);
  EXPECT_EQ(j["collisions_at_rest"].get<int>(), 1);
}

TEST(SimMetrics, robot_driven_into_the_back_of_a_walking_person_still_collides) {
  // The person walks away along x at 0.35 m/s from 1.5 m ahead; the plant
  // follows at 0.8 m/s and closes 0.45 m/s: it reaches them after about
  // (1.5 - 0.52) / 0.45 = 2.2 s. People do not react to a robot behind them.
  double end_x = 0.0;
  const nlohmann::json j = drive_at_person({{1.5, 0.0, 0.35, 0.0}, {20.0, 0.0, 0.35, 0.0}}, 0.8, 5.0, end_x);
  EXPECT_EQ(j["collisions"].get<int>(), 1);
  EXPECT_EQ(j["collisions_at_rest"].get<int>(), 0);
}

TEST(SimMetrics, clearance_above_the_contact_distance_is_no_collision) {
  Metrics m(2.0, 0.5);
  for (int i = 0; i < 100; ++i) m.tick({}, {0, 0}, {2, 0}, 5.0, kCollision_m + 0.01, 0.0, 0.01);
  EXPECT_EQ(m.json(1.0, 1.0)["collisions"].get<int>(), 0);
}

TEST(SimMetrics, following_a_distractor_counts_distractor_frames) {
  // The target stands left, a stranger right; the guider's box sits on the
  // stranger for 10 frames, then on the target for 5.
  const core::Box target{100, 100, 50, 150}, stranger{400, 100, 50, 150};
  Metrics m(2.0, 0.5);
  for (int i = 0; i < 10; ++i) m.frame(i / 30.0, following(stranger), target, {stranger}, 1.0);
  for (int i = 10; i < 15; ++i) m.frame(i / 30.0, following(target), target, {stranger}, 1.0);
  const nlohmann::json j = m.json(0.5, 1.0);
  EXPECT_EQ(j["distractor_frames"].get<int>(), 10);
  EXPECT_EQ(j["off_target_frames"].get<int>(), 10);
  EXPECT_EQ(j["on_target_frames"].get<int>(), 5);
  EXPECT_EQ(j["tracking_frames"].get<int>(), 15);
}

TEST(SimMetrics, a_box_on_nobody_is_off_target_but_not_a_distractor) {
  const core::Box target{100, 100, 50, 150}, stranger{400, 100, 50, 150}, wall{250, 0, 60, 60};
  Metrics m(2.0, 0.5);
  for (int i = 0; i < 4; ++i) m.frame(i / 30.0, following(wall), target, {stranger}, 1.0);
  const nlohmann::json j = m.json(0.2, 1.0);
  EXPECT_EQ(j["off_target_frames"].get<int>(), 4);
  EXPECT_EQ(j["distractor_frames"].get<int>(), 0);
}

/// Feeds frames f..until-1 (30 Hz) with the same guider output and truth.
void feed(Metrics& m, int& f, int until, const guider::VisionOutput& v, std::optional<core::Box> truth,
          double visibility) {
  for (; f < until; ++f) m.frame(f / 30.0, v, truth, {}, visibility);
}

TEST(SimMetrics, leaving_follow_is_a_lost_event_and_back_on_target_a_recovery) {
  const core::Box target{100, 100, 50, 150};
  Metrics m(2.0, 0.5);
  int f = 0;
  feed(m, f, 20, following(target), target, 1.0);
  feed(m, f, 30, lost(), target, 1.0);
  EXPECT_EQ(m.lost_events(), 1);
  EXPECT_EQ(m.json(1.0, 1.0)["recovered_events"].get<int>(), 0);
  feed(m, f, 40, following(target), target, 1.0);
  feed(m, f, 50, lost(), target, 1.0);  // lost again, not recovered
  const nlohmann::json j = m.json(2.0, 1.0);
  EXPECT_EQ(j["lost_events"].get<int>(), 2);
  EXPECT_EQ(j["recovered_events"].get<int>(), 1);
}

TEST(SimMetrics, out_of_view_event_recovered_only_if_tracked_after_coming_back) {
  const core::Box target{100, 100, 50, 150};
  Metrics m(2.0, 0.5);
  int f = 0;
  feed(m, f, 30, following(target), target, 1.0);   // 1 s in view
  feed(m, f, 90, lost(), std::nullopt, 0.0);        // 2 s out of view
  feed(m, f, 120, lost(), target, 1.0);             // back, not yet tracked
  feed(m, f, 150, following(target), target, 1.0);  // re-acquired 1 s after coming back
  const nlohmann::json j = m.json(5.0, 1.0);
  ASSERT_EQ(j["out_of_view_events"].size(), 1u);
  const nlohmann::json& e = j["out_of_view_events"][0];
  EXPECT_NEAR(e["out_of_view_s"].get<double>(), 2.0, 0.05);
  EXPECT_TRUE(e["recovered"].get<bool>());
  EXPECT_NEAR(e["recovery_s"].get<double>(), 1.0, 0.05);
  EXPECT_EQ(j["short_out_of_view_events"].get<int>(), 1);
  EXPECT_EQ(j["short_out_of_view_recovered"].get<int>(), 1);
}

TEST(SimMetrics, within_band_is_the_fraction_of_ticks_inside_follow_plus_minus_band) {
  // Distances 1.0, 1.6, 2.0, 2.4, 3.0 from a 2 +- 0.5 m band: 3 of 5 inside.
  Metrics m(2.0, 0.5);
  for (double d : {1.0, 1.6, 2.0, 2.4, 3.0}) m.tick({}, {0, 0}, {d, 0}, 5.0, 5.0, 0.0, 0.01);
  EXPECT_DOUBLE_EQ(m.json(0.05, 1.0)["within_band"].get<double>(), 0.6);
}

TEST(SimMetrics, box_height_ratio_is_scored_on_target_frames_with_the_whole_person_in_view) {
  // The true box is 150 px high. 10 frames with a 180 px box (ratio 1.2),
  // 10 with a 150 px box (1.0), 1 with a 300 px box (2.0): 21 scored frames.
  // Not scored: a true box clipped at the bottom edge (the person's feet out
  // of view), a box on a stranger, and frames not in FOLLOW.
  const core::Box target{100, 100, 50, 150}, stranger{400, 100, 50, 150};
  const core::Box clipped{100, 380, 50, 100};  // bottom at 480 = the image edge
  Metrics m(2.0, 0.5, 640, 480);
  int f = 0;
  const auto scaled = [](const core::Box& b, double h) { return core::Box{b.x_px, b.y_px, b.w_px, h}; };
  for (; f < 10; ++f) m.frame(f / 30.0, following(scaled(target, 180)), target, {stranger}, 1.0);
  for (; f < 20; ++f) m.frame(f / 30.0, following(target), target, {stranger}, 1.0);
  m.frame(f++ / 30.0, following(scaled(target, 300)), target, {stranger}, 1.0);
  for (; f < 31; ++f) m.frame(f / 30.0, following(scaled(clipped, 300)), clipped, {stranger}, 1.0);
  for (; f < 41; ++f) m.frame(f / 30.0, following(stranger), target, {stranger}, 1.0);
  for (; f < 51; ++f) m.frame(f / 30.0, lost(), target, {stranger}, 1.0);
  const nlohmann::json j = m.json(2.0, 1.0);
  EXPECT_EQ(j["box_height_ratio_frames"].get<int>(), 21);
  // Sorted: 10 x 1.0, 10 x 1.2, 2.0. Median = element 10 -> 1.2; p95 = element
  // floor(0.95 * 20) = 19 -> 1.2; p05 = element 1 -> 1.0.
  EXPECT_DOUBLE_EQ(j["box_height_ratio_median"].get<double>(), 1.2);
  EXPECT_DOUBLE_EQ(j["box_height_ratio_p95"].get<double>(), 1.2);
  EXPECT_DOUBLE_EQ(j["box_height_ratio_p05"].get<double>(), 1.0);
}

}  // namespace
}  // namespace followd::sim
