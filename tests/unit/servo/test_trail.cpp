// SPDX-License-Identifier: Apache-2.0
// The target's trail (servo/trail.hpp) and the search's drive along it
// (Controller, trail_speed_m_s): after a loss round a corner the robot goes
// to where she was last seen, the way she went, instead of turning in place.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

#include "closed_loop.hpp"
#include "servo/trail.hpp"

using namespace followd;
using namespace followd::servo;
using followd::servo::test::ClosedLoop;
using followd::servo::test::LoopSetup;
using LostCandidate = LoopSetup::LostCandidate;

TEST(Trail, records_the_target_in_odometry_while_the_robot_moves) {
  Trail trail(0.25);
  core::PlanarPose pose;
  trail.record(pose, 2.0, 0.0);                    // 2 m ahead at the start pose
  pose.advance(1.0, 0.0, 1.0);                     // 1 m ahead
  pose.advance(0.0, 0.5 * std::numbers::pi, 1.0);  // then a quarter turn left in place
  trail.record(pose, 2.0, 0.0);                    // 2 m ahead now: to the left of the start line
  ASSERT_EQ(trail.size(), 2u);
  EXPECT_NEAR(trail.at(0).x_m, 2.0, 1e-9);
  EXPECT_NEAR(trail.at(0).y_m, 0.0, 1e-9);
  EXPECT_NEAR(trail.end().x_m, 1.0, 1e-9);
  EXPECT_NEAR(trail.end().y_m, 2.0, 1e-9);
  // In the robot's frame the first point is now 1 m to its right.
  const TrailPoint r = pose.to_robot(trail.at(0));
  EXPECT_NEAR(r.x_m, 0.0, 1e-9);
  EXPECT_NEAR(r.y_m, -1.0, 1e-9);
  EXPECT_NEAR(pose.distance_to(trail.end()), 2.0, 1e-9);
  EXPECT_EQ(trail.nearest(pose), 0u);  // (2, 0) is 1 m from the robot at (1, 0), (1, 2) is 2 m
  // She went from (2, 0) to (1, 2).
  ASSERT_TRUE(trail.end_heading(0.5).has_value());
  EXPECT_NEAR(*trail.end_heading(0.5), std::atan2(2.0, -1.0), 1e-9);
  EXPECT_NEAR(trail.length_from(0), std::hypot(1.0, 2.0), 1e-9);
}

TEST(Trail, keeps_points_spaced_and_the_newest_where_she_is) {
  Trail trail(0.25);
  trail.record({}, 1.0, 0.0);
  trail.record({}, 1.1, 0.0);  // the second point is the newest: it moves with her
  trail.record({}, 1.2, 0.0);
  ASSERT_EQ(trail.size(), 2u);
  EXPECT_NEAR(trail.end().x_m, 1.2, 1e-9);
  trail.record({}, 1.3, 0.0);  // 0.3 m past the first: the newest (1.2) stays, a new one starts
  trail.record({}, 1.35, 0.0);
  ASSERT_EQ(trail.size(), 3u);
  EXPECT_NEAR(trail.at(1).x_m, 1.2, 1e-9);
  EXPECT_NEAR(trail.end().x_m, 1.35, 1e-9);
  EXPECT_FALSE(trail.end_heading(1.0).has_value());  // shorter than that
  trail.record({}, NAN, 0.0);                        // never a point
  EXPECT_EQ(trail.size(), 3u);
}

TEST(Trail, is_a_bounded_ring_that_keeps_the_newest_points) {
  Trail trail(0.25);
  const std::size_t n = Trail::kCapacity + 10;
  for (std::size_t i = 0; i < n; ++i) trail.record({}, 0.5 * static_cast<double>(i), 0.0);
  ASSERT_EQ(trail.size(), Trail::kCapacity);
  EXPECT_NEAR(trail.at(0).x_m, 0.5 * 10.0, 1e-9);
  EXPECT_NEAR(trail.end().x_m, 0.5 * static_cast<double>(n - 1), 1e-9);
  EXPECT_EQ(trail.nearest({}), 0u);  // the robot stands at 0: the oldest kept is nearest
  trail.clear();
  EXPECT_TRUE(trail.empty());
}

namespace {

// She walks 2.5 m ahead of the robot along +x to (5.5, 0), then turns left
// (+y) round a corner and is hidden at t = `hide_s` (behind the corner's
// building, which the camera test rig does not model).
struct Corner {
  double hide_s = 11.0;
  double speed_m_s = 0.5;
  Pose2 last_seen{};
};

servo::test::PersonMotion walk_round_corner(Corner& c) {
  return [&c](double t, double dt, plant::Person& p) {
    if (p.x_m < 5.5) {
      p.x_m = std::min(5.5, p.x_m + c.speed_m_s * dt);
    } else {
      p.y_m += c.speed_m_s * dt;
    }
    if (t < c.hide_s) c.last_seen = {p.x_m, p.y_m, 0.0};
  };
}

struct SearchRun {
  double least_to_last_seen_m = INFINITY;  ///< the robot's nearest to her last seen place after the loss
  double travel_after_loss_m = 0.0;
  double timeout_at_s = INFINITY;  ///< first step with kSearchTimeout
  double max_extension_s = 0.0;
  long trail_steps = 0;
};

/// What else the corner's search is given (the defaults: the turn toward her side, nothing seen).
struct CornerSearch {
  double trail_max_s = ServoParams{}.trail_max_s;
  double trail_stall_s = ServoParams{}.trail_stall_s;
  core::Side side = core::Side::kLeft;
  std::optional<LostCandidate> candidate{};
};

SearchRun run_corner(double trail_speed_m_s, const CornerSearch& search = {}) {
  LoopSetup s;
  s.servo.trail_speed_m_s = trail_speed_m_s;
  s.servo.trail_max_s = search.trail_max_s;
  s.servo.trail_stall_s = search.trail_stall_s;
  s.search_when_lost = search.side;
  s.candidate_while_lost = search.candidate;
  Corner corner;
  s.hidden_from_s = corner.hide_s;
  ClosedLoop loop(s, Pose2{}, plant::Person{2.5, 0.0});
  const auto motion = walk_round_corner(corner);
  (void)loop.run(corner.hide_s, motion);
  SearchRun r;
  Pose2 before = loop.robot();
  const double dt = 0.1;
  for (double t = corner.hide_s; t < corner.hide_s + 30.0; t += dt) {
    (void)loop.run(dt, motion);
    const Pose2 now = loop.robot();
    r.travel_after_loss_m += std::hypot(now.x_m - before.x_m, now.y_m - before.y_m);
    before = now;
    r.least_to_last_seen_m = std::min(
        r.least_to_last_seen_m, std::hypot(now.x_m - corner.last_seen.x_m, now.y_m - corner.last_seen.y_m));
    const StepOutput& o = loop.last_output();
    r.max_extension_s = std::max(r.max_extension_s, o.search_extension_s);
    if (o.trail_driving) ++r.trail_steps;
    if (std::getenv("TRAIL_TRACE"))
      std::printf("t %.1f x %.2f y %.2f yaw %.2f v %.2f w %.2f trail %d ext %.2f reason %s mode %s\n", t,
                  now.x_m, now.y_m, now.yaw_rad, o.twist.linear_m_s, o.twist.angular_rad_s,
                  o.trail_driving ? 1 : 0, o.search_extension_s,
                  std::string(to_string(o.stop_reason)).c_str(), std::string(to_string(o.mode)).c_str());
    if (o.stop_reason == StopReason::kSearchTimeout && !std::isfinite(r.timeout_at_s)) r.timeout_at_s = t;
  }
  return r;
}

}  // namespace

TEST(TrailDrive, after_a_loss_round_a_corner_the_search_drives_to_where_she_was_last_seen) {
  const SearchRun in_place = run_corner(0.0);  // off: the search turns where it lost her
  const SearchRun trail = run_corner(0.3);
  const ServoParams p;
  EXPECT_LT(in_place.travel_after_loss_m, 0.4);
  EXPECT_EQ(in_place.trail_steps, 0);
  EXPECT_GT(in_place.least_to_last_seen_m, p.trail_standoff_m + 0.5);
  // The drive reaches her last place's standoff (within the braking slack).
  EXPECT_LT(trail.least_to_last_seen_m, p.trail_standoff_m + 0.15);
  EXPECT_GT(trail.trail_steps, 0);
}

TEST(TrailDrive, the_drive_extends_the_search_time_out_by_its_own_time_and_no_more_than_trail_max_s) {
  const SearchRun in_place = run_corner(0.0);
  const SearchRun trail = run_corner(0.3);
  const ServoParams p;
  ASSERT_TRUE(std::isfinite(in_place.timeout_at_s));
  ASSERT_TRUE(std::isfinite(trail.timeout_at_s));  // she never comes back: it still stops
  EXPECT_EQ(in_place.max_extension_s, 0.0);
  EXPECT_GT(trail.max_extension_s, 1.0);
  EXPECT_LE(trail.max_extension_s, p.trail_max_s + 0.02);
  EXPECT_NEAR(trail.timeout_at_s - in_place.timeout_at_s, trail.max_extension_s, 0.25);
}

TEST(TrailDrive, a_trail_end_farther_than_the_drive_goes_in_trail_max_s_is_not_driven) {
  // Where she ran off to (gone: faster than the robot, lost metres ahead):
  // a drive that would give up on the way only extends the search.
  const SearchRun reached = run_corner(0.3);
  const SearchRun beyond =
      run_corner(0.3, {.trail_max_s = 2.0});  // 0.6 m of drive: her last place is farther
  EXPECT_GT(reached.trail_steps, 0);
  EXPECT_EQ(beyond.trail_steps, 0);
  EXPECT_EQ(beyond.max_extension_s, 0.0);
  EXPECT_LT(beyond.travel_after_loss_m, 0.4);  // it searches where it lost her
}

TEST(TrailDrive, the_re_acquirers_prediction_does_not_hold_the_drive_a_candidate_being_confirmed_does) {
  // The vision worker reports the re-acquirer's prediction of where she
  // should be (no detection there) as the search's candidate, marked as an
  // aim. After the long walk's no_person loss behind the kiosk it pointed
  // into the kiosk's shadow; as a candidate it held the drive for the whole
  // search (289.6-297.3 s, STOPPED). Here it points toward her side, so the
  // search turns that way as the sweep would.
  const core::Point2 toward_her_side{20.0, 240.0};
  const SearchRun aim = run_corner(0.3, {.candidate = LostCandidate{toward_her_side, true}});
  const SearchRun seen = run_corner(0.3, {.candidate = LostCandidate{toward_her_side, false}});
  const ServoParams p;
  EXPECT_GT(aim.trail_steps, 0);
  EXPECT_LT(aim.least_to_last_seen_m, p.trail_standoff_m + 0.15);
  // A detection being confirmed may be her: the turn faces it, nothing drives.
  EXPECT_EQ(seen.trail_steps, 0);
  EXPECT_LT(seen.travel_after_loss_m, 0.4);
}

TEST(TrailDrive, its_own_turn_in_place_toward_the_trail_is_not_a_stall) {
  // The search turns right first (the wrong side: she went left round the
  // corner), so the drive starts by turning back left toward her trail, in
  // place, for longer than trail_stall_s. That turn is the drive's progress:
  // counted as blocked, the long walk's kiosk drive (292 s) quit 2.1 m short
  // of her last place. trail_max_s is raised so that the trail from where the
  // robot faces after the wrong-way look is within reach; trail_stall_s is
  // shortened below the turn's time (the kiosk's turn after a pass was longer
  // than the default 4 s).
  const SearchRun r =
      run_corner(0.3, {.trail_max_s = 20.0, .trail_stall_s = 1.0, .side = core::Side::kRight});
  const ServoParams p;
  EXPECT_LT(r.least_to_last_seen_m, p.trail_standoff_m + 0.15);
  EXPECT_GT(r.travel_after_loss_m, 2.0);
}

namespace {

struct Refind {
  double at_s = INFINITY;  ///< first step following her again after the loss
  long trail_steps = 0;    ///< steps of the trail drive before that
};

// She stands 3 m ahead and the robot closes to 2 m; at 6 s she is hidden
// (behind something the camera rig does not model) and steps 45 deg left of
// the robot, 2 m from it: outside the image (35 deg half view), where the
// search's turn in place toward her side (left) looks first. From 7 s the
// camera sees her when she is in the image.
Refind refind_after_a_step_aside(double trail_speed_m_s) {
  LoopSetup s;
  s.servo.trail_speed_m_s = trail_speed_m_s;
  s.search_when_lost = core::Side::kLeft;
  s.hidden_from_s = 6.0;
  s.hidden_until_s = 7.0;
  ClosedLoop loop(s, Pose2{}, plant::Person{3.0, 0.0});
  (void)loop.run(s.hidden_from_s, servo::test::stand_still());
  const Pose2 at_loss = loop.robot();
  const double aside = at_loss.yaw_rad + std::numbers::pi / 4.0;
  const plant::Person stepped{at_loss.x_m + 2.0 * std::cos(aside), at_loss.y_m + 2.0 * std::sin(aside)};
  const servo::test::PersonMotion step_aside = [&](double, double, plant::Person& p) { p = stepped; };
  Refind r;
  const double dt = 0.01;
  for (double t = s.hidden_from_s; t < s.hidden_from_s + 20.0 && !std::isfinite(r.at_s); t += dt) {
    (void)loop.run(dt, step_aside);
    const StepOutput& o = loop.last_output();
    if (o.trail_driving) ++r.trail_steps;
    if (t > s.hidden_from_s + 0.5 && o.mode != Mode::kSearching && o.stop_reason == StopReason::kNone)
      r.at_s = t;
  }
  return r;
}

}  // namespace

TEST(TrailDrive, waits_for_the_turn_in_places_first_look_toward_her_side) {
  // She steps out where the turn in place looks first (pillar seed 1: the
  // turn re-found her at 19.34 s; the drive, started at once, turned toward
  // its trail and went round the pillar, and she was not re-found: SEARCH;
  // the long walk's pillar: re-found 7 s late). The drive waits until the
  // image's edge on her side has swept half a view (and while a candidate
  // is being confirmed): she is re-found as soon as without the drive.
  const Refind in_place = refind_after_a_step_aside(0.0);
  const Refind trail = refind_after_a_step_aside(0.3);
  std::printf("re-found at %.2f s turning in place, %.2f s with the trail drive (%ld drive steps)\n",
              in_place.at_s, trail.at_s, trail.trail_steps);
  ASSERT_TRUE(std::isfinite(in_place.at_s));
  EXPECT_LT(in_place.at_s, 7.5);  // as soon as she may be seen, the turn having turned toward her
  EXPECT_NEAR(trail.at_s, in_place.at_s, 0.05);
  EXPECT_EQ(trail.trail_steps, 0);
}
