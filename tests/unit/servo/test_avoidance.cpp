// SPDX-License-Identifier: Apache-2.0
// Obstacle passing (servo/obstacle_avoid.hpp): the rules on their own, and the
// robot following a person past a pillar seen by the three default ultrasonic
// sensors, in a closed loop against the kinematic plant; the protective stop
// stays the hard limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <numbers>
#include <vector>

#include "closed_loop.hpp"
#include "servo/obstacle_avoid.hpp"

using namespace followd;
using namespace followd::servo;
using namespace followd::servo::test;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// config/followd.toml's layout: front, 40 deg left, 40 deg right, 30 deg beams, at the axis.
const RangeMount kFront{0.0, 0.0, 0.0, 15 * kDeg};
const RangeMount kLeft{0.0, 0.0, 40 * kDeg, 15 * kDeg};
const RangeMount kRight{0.0, 0.0, -40 * kDeg, 15 * kDeg};

LoopSetup three_sensors() {
  LoopSetup s;
  s.servo.range_mounts = {kFront, kLeft, kRight};
  s.protective_resume_s = 2.0;  // guider.protective_resume_s
  return s;
}

void print(const char* name, const LoopTrace& t, const ClosedLoop& loop) {
  std::printf(
      "%s: robot (%.2f, %.2f), clearance min %.3f m, final distance %.2f m, w [%.2f, %.2f], avoiding %ld "
      "steps, "
      "latched %ld steps (now %d)\n",
      name, loop.robot().x_m, loop.robot().y_m, t.min_clearance_m, t.final_distance_m, t.min_angular_rad_s,
      t.max_angular_rad_s, t.avoiding_steps, t.latched_steps,
      loop.last_output().protective_stop_latched ? 1 : 0);
}

// When the front beam looked and when the right beam's echo came, in
// front_look_then_right_echo.
const core::Timestamp kFrontLook = ClosedLoop::stamp(1.0);
const core::Timestamp kRightEcho = ClosedLoop::stamp(1.5);

/// The robot faced 25 deg right of its final heading, where the front beam
/// (-40..-10 deg of the final heading) looked at kFrontLook (an echo at
/// `front_range_m`, or nothing when not `front_valid`); then it turned back
/// left and the right beam (-55..-25 deg) had an echo at 0.55 m at
/// kRightEcho. Alone that echo may come from the right beam's inner edge,
/// in the path (0.55 sin 36 deg = 0.32 m beside the centre line, 0.44 m
/// ahead); a front look that found nothing cleared that part of the arc.
ObstacleAvoid front_look_then_right_echo(const ServoParams& p, bool front_valid, double front_range_m) {
  ObstacleAvoid a(p);
  a.move(0.0, -25 * kDeg, 1.0);
  a.look(0, kFront, front_valid, front_range_m, kFrontLook);
  a.move(0.0, 25 * kDeg, 1.0);
  a.look(2, kRight, true, 0.55, kRightEcho);
  return a;
}

/// One control step as the Controller makes it: the fresh echoes' marks, then the rules.
AvoidCommand step_with(ObstacleAvoid& a, std::vector<Echo> echoes, double bearing_rad, double v, double w,
                       double speed = 0.0) {
  a.mark({echoes.data(), echoes.size()}, core::Timestamp{});
  AvoidInput in;
  in.echoes = {echoes.data(), echoes.size()};
  in.bearing_rad = bearing_rad;
  in.v_m_s = v;
  in.w_rad_s = w;
  in.speed_m_s = speed;
  return a.step(in);
}

}  // namespace

TEST(ObstacleAvoid, path_ahead_is_the_nearest_arc_point_inside_the_path) {
  // Front beam, 1 m: the arc's centre is 1 m ahead, its edges (15 deg) 0.97 m.
  EXPECT_NEAR(*path_ahead_m(kFront, 1.0, 0.35), std::cos(15 * kDeg), 1e-9);
  // Side beam: its inner edge (25 deg) is inside the path for ranges below
  // 0.35 / sin 25 = 0.83 m, not beyond. At 0.6 m the arc is inside it out to
  // asin(0.35 / 0.6) = 35.7 deg; the nearest sample there is at 32.5 deg
  // (9 samples, 3.75 deg apart).
  EXPECT_NEAR(*path_ahead_m(kRight, 0.6, 0.35), 0.6 * std::cos(32.5 * kDeg), 1e-9);
  EXPECT_FALSE(path_ahead_m(kRight, 0.9, 0.35).has_value());
  // echo_in_path is the same test against the stop distance.
  EXPECT_TRUE(echo_in_path(kRight, 0.6, 0.51, 0.35));
  EXPECT_FALSE(echo_in_path(kRight, 0.6, 0.50, 0.35));
}

TEST(ObstacleAvoid, speed_is_capped_to_stop_short_of_the_stop_distance) {
  const ServoParams p;
  ObstacleAvoid a(p);
  // Nothing in the path: the command is left alone.
  const AvoidCommand free = step_with(a, {{kFront, 3.0}}, 0.0, 1.2, 0.1);
  EXPECT_EQ(free.v_m_s, 1.2);
  EXPECT_EQ(free.w_rad_s, 0.1);
  EXPECT_FALSE(free.active());
  // 1.2 m ahead: 0.67 m of room (less the noise margin): at most
  // sqrt(2 * 0.5 * 1.5 * 0.67) = 1.0 m/s, whose stop distance fits the room.
  const AvoidCommand near = step_with(a, {{kFront, 1.2}}, 0.0, 1.2, 0.1);
  EXPECT_LT(near.v_m_s, 1.01);
  EXPECT_GT(near.v_m_s, 0.9);
  const double v = near.v_m_s;
  EXPECT_LT(v * p.obstacle_latency_s + v * v / (2 * p.emergency_decel_m_s2) + p.obstacle_margin_m,
            *path_ahead_m(kFront, 1.2, p.body_half_width_m));
  // Off: untouched.
  ServoParams off = p;
  off.avoid_distance_m = 0.0;
  ObstacleAvoid none(off);
  EXPECT_EQ(step_with(none, {{kFront, 0.6}}, 0.0, 1.2, 0.1).v_m_s, 1.2);
}

TEST(ObstacleAvoid, blocked_on_one_side_turns_away_while_the_target_stays_in_view) {
  const ServoParams p;
  ObstacleAvoid a(p);
  // Right sensor 0.55 m (inside the path's stop distance at its inner edge): turn left in place.
  const AvoidCommand c = step_with(a, {{kRight, 0.55}}, 0.1, 0.3, -0.3);
  EXPECT_EQ(c.turn_away_from, -1);
  EXPECT_EQ(c.v_m_s, 0.0);
  EXPECT_EQ(c.w_rad_s, p.avoid_turn_rad_s);
  // The target at the limit on the right: hold, do not turn it out of view.
  const AvoidCommand held = step_with(a, {{kRight, 0.55}}, p.avoid_max_target_bearing_rad, 0.3, -0.3);
  EXPECT_EQ(held.turn_away_from, -1);
  EXPECT_EQ(held.w_rad_s, 0.0);
  // Near the limit it slows into it (the law's gain on the bearing): a flat
  // rate carried the long walk's centred person 0.15 rad past it, out of view.
  const AvoidCommand slowing =
      step_with(a, {{kRight, 0.55}}, p.avoid_max_target_bearing_rad - 0.05, 0.3, -0.3);
  EXPECT_NEAR(slowing.w_rad_s, p.gain_p * 0.05, 1e-9);
  EXPECT_LT(slowing.w_rad_s, p.avoid_turn_rad_s);
  // Beyond it (the person walks on that way): turn back toward them, in place.
  const AvoidCommand back = step_with(a, {{kRight, 0.55}}, p.avoid_max_target_bearing_rad + 0.1, 0.3, -0.3);
  EXPECT_EQ(back.turn_away_from, -1);
  EXPECT_EQ(back.v_m_s, 0.0);
  EXPECT_NEAR(back.w_rad_s, -std::min(p.gain_p * 0.1, p.avoid_turn_rad_s), 1e-9);
  // Mirrored.
  ObstacleAvoid b(p);
  EXPECT_EQ(step_with(b, {{kLeft, 0.55}}, -0.1, 0.3, 0.3).w_rad_s, -p.avoid_turn_rad_s);
  // Front blocked: it takes the side of a side sensor that sees something near on one side only ...
  ObstacleAvoid f(p);
  EXPECT_EQ(step_with(f, {{kFront, 0.55}, {kLeft, 0.8}}, 0.0, 0.3, 0.0).turn_away_from, 1);
  // ... and with no side (or both) to tell, it does not turn: it stands.
  ObstacleAvoid g(p);
  const AvoidCommand dead = step_with(g, {{kFront, 0.55}}, 0.0, 0.3, 0.2);
  EXPECT_EQ(dead.turn_away_from, 0);
  EXPECT_EQ(dead.w_rad_s, 0.2);
  EXPECT_LT(dead.v_m_s, p.avoid_creep_m_s);
  ObstacleAvoid h(p);
  EXPECT_EQ(step_with(h, {{kFront, 0.55}, {kLeft, 0.8}, {kRight, 0.9}}, 0.0, 0.3, 0.2).turn_away_from, 0);
}

TEST(ObstacleAvoid, the_turn_away_goes_on_to_where_the_targets_box_reaches_the_image_edge) {
  // With the box known, the limit is where it reaches the image's edge on
  // the obstacle's side, not the fixed avoid_max_target_bearing_rad (pillar
  // seed 2: held at 0.4 rad beside the pillar until the end of the run, a
  // little more turn clearing its path with the box still in view).
  const ServoParams p;
  ObstacleAvoid a(p);
  const auto step_in_view = [&](double bearing_rad, double right_limit_rad) {
    const std::vector<Echo> echoes{{kRight, 0.55}};
    AvoidInput in;
    in.echoes = {echoes.data(), echoes.size()};
    in.bearing_rad = bearing_rad;
    in.v_m_s = 0.3;
    in.w_rad_s = -0.3;
    in.in_view_left_rad = 0.2;  // the other side's edge has no say
    in.in_view_right_rad = right_limit_rad;
    return a.step(in);
  };
  const double beyond = p.avoid_max_target_bearing_rad + 0.05;
  // Past the fixed limit, short of the edge's: still turning away (left), slowing into it.
  const AvoidCommand on = step_in_view(beyond, beyond + 0.1);
  EXPECT_EQ(on.turn_away_from, -1);
  EXPECT_EQ(on.v_m_s, 0.0);
  EXPECT_NEAR(on.w_rad_s, p.gain_p * 0.1, 1e-9);
  // At the edge's limit: hold; beyond it: back toward the target, in place.
  EXPECT_NEAR(step_in_view(beyond, beyond).w_rad_s, 0.0, 1e-12);
  EXPECT_NEAR(step_in_view(beyond, beyond - 0.05).w_rad_s, -p.gain_p * 0.05, 1e-9);
  // No box (the search's drive): the fixed limit, which it is past.
  EXPECT_NEAR(step_with(a, {{kRight, 0.55}}, beyond, 0.3, -0.3).w_rad_s, -p.gain_p * 0.05, 1e-9);
}

TEST(ObstacleAvoid, passing_holds_the_turn_back_until_the_robot_has_driven_past) {
  ServoParams p;
  p.range_mounts = {kFront, kLeft, kRight};
  ObstacleAvoid a(p);
  // Turned away from the right: 0.7 m, its arc's inner part within the
  // passing berth (its outer edge 0.57 m beside the line: a remembered edge
  // nearer the line than the berth would hold the straight drive, see
  // a_remembered_edge_beside_the_body_keeps_the_berth_of_the_straight_drive).
  ASSERT_EQ(step_with(a, {{kRight, 0.7}}, 0.1, 0.3, -0.3).turn_away_from, -1);
  // The right sensor still sees it, out of the passing berth (the margin of the
  // centre line) but near: no turn back to the right.
  AvoidCommand c = step_with(a, {{kRight, 0.9}}, 0.3, 0.3, -0.5, 0.3);
  EXPECT_EQ(c.passing_side, -1);
  EXPECT_EQ(c.w_rad_s, 0.0);
  // A turn away from it is left alone.
  EXPECT_EQ(step_with(a, {{kRight, 0.9}}, -0.1, 0.3, 0.2, 0.3).w_rad_s, 0.2);
  // The law only turning (target far off-axis): creep on instead of standing beside it.
  c = step_with(a, {{kRight, 0.9}}, 0.4, 0.0, -1.0, 0.0);
  EXPECT_EQ(c.w_rad_s, 0.0);
  EXPECT_NEAR(c.v_m_s, p.avoid_creep_m_s, 1e-12);
  // Gone from the sensor: still held while standing still ...
  for (int i = 0; i < 500; ++i) c = step_with(a, {}, 0.3, 0.0, -0.5, 0.0);
  EXPECT_EQ(c.passing_side, -1);
  // ... and after avoid_pass_m of travel (0.3 m/s for 0.01 s a step, the
  // right sonar finding nothing within its beam) while where the echo may
  // have come from (the 0.7 m arc's outer edge) is still beside the body, in
  // no beam: not seen is not passed (pillar seed 1: released there, turned
  // back and drove at it, at rest 0.47 m from it) ...
  int step = 0;
  const auto drive = [&] {
    a.move(0.3, 0.0, 0.01);
    a.look(2, kRight, false, 0.0, ClosedLoop::stamp(0.01 * ++step));
    return step_with(a, {}, 0.3, 0.3, -0.5, 0.3);
  };
  const int steps = static_cast<int>(p.avoid_pass_m / (0.3 * 0.01)) + 2;
  for (int i = 0; i < steps; ++i) c = drive();
  EXPECT_EQ(c.passing_side, -1);
  EXPECT_EQ(c.w_rad_s, 0.0);
  // ... released once the robot has driven on past it (2 m: every point of
  // that arc is then more than the berth / sin 55 deg away).
  for (int i = 0; i < 700 && c.passing_side != 0; ++i) c = drive();
  EXPECT_EQ(c.passing_side, 0);
  EXPECT_EQ(c.w_rad_s, -0.5);
}

TEST(ObstacleSteering, pillar_left_of_the_line_is_passed_instead_of_waited_at) {
  // The person walks straight along y = 0 at 0.5 m/s past a pillar (0.15 m
  // radius) 0.6 m to the left of their line: its surface is 0.45 m from the
  // robot's centre line, outside the 0.35 m path, but the left sensor's echo
  // can come from its beam's inner edge (25 deg), which is in the path: the
  // stop alone latches at the pillar and never releases (the echo stays in
  // the path), the robot standing there while the person walks away (the
  // pillar scenario). With the passing rules the robot turns away, drives
  // past and follows on.
  LoopSetup setup = three_sensors();
  setup.pillars = {{4.5, 0.6, 0.15}};
  ClosedLoop loop(setup, Pose2{}, plant::Person{2.0, 0.0});
  const LoopTrace t = loop.run(30.0, walk_straight(0.5));
  print("passing", t, loop);
  EXPECT_GT(t.avoiding_steps, 0);
  EXPECT_GE(t.min_clearance_m, 0.3);
  EXPECT_GT(loop.robot().x_m, 4.5 + 1.0);  // past it
  EXPECT_FALSE(loop.last_output().protective_stop_latched);
  EXPECT_NEAR(t.final_distance_m, 2.0, 0.6);

  LoopSetup stop_only = setup;
  stop_only.servo.avoid_distance_m = 0.0;
  ClosedLoop waiting(stop_only, Pose2{}, plant::Person{2.0, 0.0});
  const LoopTrace w = waiting.run(30.0, walk_straight(0.5));
  print("stop only", w, waiting);
  EXPECT_GT(w.latched_steps, 1000);  // over 10 s
  EXPECT_EQ(t.latched_steps, 0);
  EXPECT_LT(waiting.robot().x_m, 4.5);
  EXPECT_GT(w.final_distance_m, 5.0);
}

TEST(ObstacleSteering, obstacle_dead_ahead_is_approached_without_latching_the_stop) {
  // A wide obstacle (0.5 m radius) right on the line to a person standing
  // behind it (the camera sees over it): nothing tells a side, so the robot
  // does not turn; the approach cap brings it to rest short of the stop
  // distance at the normal rate instead of latching the stop at speed.
  LoopSetup setup = three_sensors();
  setup.pillars = {{3.0, 0.0, 0.5}};
  ClosedLoop loop(setup, Pose2{}, plant::Person{5.0, 0.0});
  const LoopTrace t = loop.run(20.0, stand_still());
  print("dead ahead", t, loop);
  EXPECT_EQ(t.latched_steps, 0);
  EXPECT_GE(t.min_clearance_m, setup.servo.obstacle_margin_m);
  EXPECT_NEAR(loop.last_output().twist.linear_m_s, 0.0, 1e-3);
  EXPECT_NEAR(loop.robot().y_m, 0.0, 1e-6);
  EXPECT_LT(std::max(-t.min_angular_rad_s, t.max_angular_rad_s), 1e-6);

  LoopSetup stop_only = setup;
  stop_only.servo.avoid_distance_m = 0.0;
  ClosedLoop latching(stop_only, Pose2{}, plant::Person{5.0, 0.0});
  const LoopTrace s = latching.run(20.0, stand_still());
  print("stop only", s, latching);
  EXPECT_GT(s.latched_steps, 0);
  EXPECT_LT(s.min_clearance_m, t.min_clearance_m);
}

TEST(ObstacleSteering, echoes_out_of_the_path_leave_the_command_bit_for_bit) {
  // The person walks a left curve; a pillar 2 m to the right of their start
  // line: the right sensor sees it, never in the path: every step's command
  // is the one of the stop-only law, bit for bit.
  LoopSetup setup = three_sensors();
  setup.pillars = {{4.0, -2.0, 0.15}};
  setup.record_commands = true;
  LoopSetup stop_only = setup;
  stop_only.servo.avoid_distance_m = 0.0;
  ClosedLoop with(setup, Pose2{}, plant::Person{2.0, 0.0});
  ClosedLoop without(stop_only, Pose2{}, plant::Person{2.0, 0.0});
  const LoopTrace a = with.run(20.0, walk_circle(0.5, 8.0));
  const LoopTrace b = without.run(20.0, walk_circle(0.5, 8.0));
  EXPECT_GT(a.echo_steps, 100);
  EXPECT_EQ(a.avoiding_steps, 0);
  ASSERT_EQ(a.commands.size(), b.commands.size());
  for (std::size_t i = 0; i < a.commands.size(); ++i) {
    ASSERT_EQ(a.commands[i].linear_m_s, b.commands[i].linear_m_s) << "step " << i;
    ASSERT_EQ(a.commands[i].angular_rad_s, b.commands[i].angular_rad_s) << "step " << i;
  }
}

TEST(ObstacleAvoid, a_side_echo_where_an_earlier_look_saw_nothing_is_not_in_the_path) {
  // The front beam saw nothing where the right beam's 0.55 m echo may be in
  // the path (inside the 0.5 m stop distance): it comes from the arc's outer
  // part, beside the path. Trusted at a creep only, and for avoid_memory_s.
  const ServoParams p;
  ObstacleAvoid a = front_look_then_right_echo(p, false, 0.0);
  const core::Timestamp t1 = kRightEcho;
  EXPECT_TRUE(echo_in_path(kRight, 0.55, p.obstacle_margin_m, p.body_half_width_m));
  EXPECT_FALSE(a.echo_in_path(kRight, 0.55, p.obstacle_margin_m, 0.0, t1));
  EXPECT_TRUE(a.echo_in_path(kRight, 0.55, p.obstacle_margin_m, 1.0, t1));  // at speed: not trusted
  EXPECT_TRUE(a.echo_in_path(kRight, 0.55, p.obstacle_margin_m, 0.0,
                             ClosedLoop::stamp(1.0 + p.avoid_memory_s + 0.1)));
  // The front beam's look had found something at 0.5 m instead: nothing is cleared.
  const ObstacleAvoid b = front_look_then_right_echo(p, true, 0.5);
  EXPECT_TRUE(b.echo_in_path(kRight, 0.55, p.obstacle_margin_m, 0.0, t1));
  // An echo nearer than the margin is never cleared (the front look saw nothing there either).
  const core::Timestamp t2 = ClosedLoop::stamp(1.6);
  a.look(2, kRight, true, 0.45, t2);
  EXPECT_TRUE(a.echo_in_path(kRight, 0.45, p.obstacle_margin_m, 0.0, t2));
}

TEST(ObstacleSteering, search_after_a_loss_behind_an_obstacle_drives_round_it) {
  // The robot stands 0.55 m from a wide obstacle (0.6 m radius, its centre
  // 0.35 m right of the robot's line) the person went out of view behind,
  // to the right (the corner scenario's kiosk): the turn in place alone
  // never sees behind it. The search drives on, the passing rules holding
  // its turn back until the obstacle is passed, and curves round its far
  // side, under the stop distance.
  LoopSetup setup = three_sensors();
  setup.pillars = {{1.13, -0.35, 0.6}};
  setup.search_when_lost = core::Side::kRight;
  setup.target_hidden = true;
  setup.servo.search_drive_m_s = 0.4;  // off by default
  const plant::Person hidden{4.0, -1.5};
  ClosedLoop loop(setup, Pose2{}, hidden);
  const LoopTrace t = loop.run(setup.servo.search_timeout_s, stand_still());
  print("search round", t, loop);
  EXPECT_GT(t.avoiding_steps, 0);
  EXPECT_GE(t.min_clearance_m, 0.3);
  // Past the obstacle's centre and round toward its far (right) side.
  EXPECT_GT(loop.robot().x_m, 1.13);
  EXPECT_LT(loop.robot().yaw_rad, 0.0);

  LoopSetup in_place = setup;
  in_place.servo.search_drive_m_s = 0.0;
  ClosedLoop turning(in_place, Pose2{}, hidden);
  const LoopTrace s = turning.run(in_place.servo.search_timeout_s, stand_still());
  print("search in place", s, turning);
  EXPECT_NEAR(turning.robot().x_m, 0.0, 1e-6);
  EXPECT_NEAR(turning.robot().y_m, 0.0, 1e-6);
  // Nearer to where the person went (4, -1.5) than standing there.
  EXPECT_LT(t.final_distance_m, s.final_distance_m - 0.4);
}

TEST(ObstacleSteering, search_with_nothing_near_turns_in_place) {
  // Nothing within avoid_distance_m ahead or on the search side (a pillar
  // 0.8 m to the left): the search's drive stays off.
  LoopSetup setup = three_sensors();
  setup.pillars = {{0.4, 0.9, 0.15}};
  setup.search_when_lost = core::Side::kRight;
  setup.target_hidden = true;
  setup.servo.search_drive_m_s = 0.4;
  ClosedLoop loop(setup, Pose2{}, plant::Person{4.0, -1.5});
  const LoopTrace t = loop.run(3.0, stand_still());
  print("search, obstacle on the other side", t, loop);
  EXPECT_NEAR(loop.robot().x_m, 0.0, 1e-6);
  EXPECT_NEAR(loop.robot().y_m, 0.0, 1e-6);
  EXPECT_LT(t.min_angular_rad_s, -0.4);
}

TEST(ObstacleAvoid, what_lies_within_the_margin_of_the_centre_line_is_driven_round) {
  // The right sensor's echo at 0.7 m: its axis point is 0.45 m beside the
  // centre line, outside the stop's 0.35 m path but inside the margin
  // (0.5 m), and 0.54 m ahead. The stop would let the robot brush past it
  // (the pillar scenario: at rest beside it at 0.41-0.44 m); the passing
  // berth blocks and turns away from it.
  const ServoParams p;
  ObstacleAvoid a(p);
  const AvoidCommand c = step_with(a, {{kRight, 0.7}}, 0.0, 0.3, 0.0);
  EXPECT_EQ(c.turn_away_from, -1);
  EXPECT_EQ(c.v_m_s, 0.0);
  // Beyond the margin of the line (1.0 m: 0.64 m beside it at the axis), only slowed if at all.
  EXPECT_EQ(step_with(a, {{kRight, 1.0}}, 0.0, 0.3, 0.0).turn_away_from, 0);
}

TEST(ObstacleAvoid, a_remembered_edge_beside_the_body_keeps_the_berth_of_the_straight_drive) {
  // Blocked by the right sensor's echo at 0.54 m, the robot turns away; then
  // it has turned 6 deg left: the arc's outer edge (55 deg right) is now
  // 61 deg right, out of every beam, 0.26 m ahead and 0.47 m beside the
  // centre line: a straight drive would pass within the 0.5 m margin of
  // what may be there, unseen (the long walk's pillar, 180.8-182.0 s: the
  // pass's creep from 0.552 to 0.496 m). It is driven round like the echo.
  ServoParams p;
  p.range_mounts = {kFront, kLeft, kRight};
  ObstacleAvoid a(p);
  ASSERT_EQ(step_with(a, {{kRight, 0.54}}, 0.1, 0.3, -0.3).turn_away_from, -1);
  a.move(0.0, 6 * kDeg, 1.0);
  // The law only turning toward her (far right): no creep past the edge ...
  AvoidCommand c = step_with(a, {}, 0.5, 0.0, -1.0);
  EXPECT_EQ(c.v_m_s, 0.0);
  EXPECT_EQ(c.turn_away_from, -1);  // her bearing is past the turn away's limit: no turn away
  // ... nor the law's own drive; with her ahead it turns away from the edge.
  c = step_with(a, {}, 0.1, 0.3, -0.2);
  EXPECT_EQ(c.v_m_s, 0.0);
  EXPECT_EQ(c.w_rad_s, p.avoid_turn_rad_s);
  // Turned on until the edge lies beyond the margin of the line (70 deg
  // right: 0.51 m; the arc's inner edge, 40 deg right now, is in the right
  // beam: the live echo stands for it): the pass's creep goes on.
  a.move(0.0, 9 * kDeg, 1.0);
  c = step_with(a, {}, 0.5, 0.0, -1.0);
  EXPECT_EQ(c.turn_away_from, 0);
  EXPECT_EQ(c.passing_side, -1);
  EXPECT_EQ(c.w_rad_s, 0.0);
  EXPECT_NEAR(c.v_m_s, p.avoid_creep_m_s, 1e-12);
}

TEST(ObstacleAvoid, an_old_look_from_elsewhere_does_not_unmark_where_a_side_echo_leaves_the_beam) {
  // Corner seed 3 with the trail drive (0.488 m): the front beam saw nothing
  // within 1 m from 0.4 m back on the approach, 5 s ago; in odometry that
  // look covers the point 0.9 m ahead of where it was taken. Now, turned 55
  // deg left, the right beam has an echo at 0.5 m whose arc's outer edge (55
  // deg right) lies on that point. The old look is no evidence there: the
  // odometry drifts between two places (4 deg and 0.1 m in that scenario:
  // the look had seen the corner itself). The edge is marked, and once a
  // further turn has taken it out of every beam (65 deg right, 0.45 m beside
  // the line, 0.21 m ahead) a straight drive is turned away from it. Marked
  // only where the clear space of the last 6 s had not cleared it (the
  // default avoid_unmark_look_s, kept for the long walk: see the param), the
  // edge was lost and the drive went on at the law's speed.
  ServoParams p;
  p.range_mounts = {kFront, kLeft, kRight};
  p.avoid_unmark_look_s = 1.0;
  ObstacleAvoid a(p);
  a.look(0, kFront, false, 0.0, ClosedLoop::stamp(1.0));
  a.move(0.4, 0.0, 1.0);
  a.move(0.0, 55 * kDeg, 1.0);
  const core::Timestamp now = ClosedLoop::stamp(6.0);
  const std::vector<Echo> right{{kRight, 0.5}};
  a.look(2, kRight, true, 0.5, now);
  a.mark({right.data(), right.size()}, now);
  a.move(0.0, 10 * kDeg, 1.0);
  const AvoidCommand c = step_with(a, {}, 0.0, 0.3, 0.0);
  EXPECT_EQ(c.v_m_s, 0.0);
  EXPECT_EQ(c.turn_away_from, -1);
}

TEST(ObstacleAvoid, an_echo_inside_the_creeps_stopping_distance_is_not_explained_away) {
  // The front beam found the inner part of the right beam's arc clear
  // (front_look_then_right_echo). At rest
  // the 0.55 m echo is taken from its outer part; at a 0.2 m/s creep the
  // robot covers 0.07 m before it stops (latency, emergency rate), so it
  // could not stop outside the margin of an echo this near: it stands whole
  // (corner's kiosk, kiosk15: the search's drive latched at a 0.49 m reading
  // and came to rest 0.47 m from it).
  const ServoParams p;
  ObstacleAvoid a = front_look_then_right_echo(p, false, 0.0);
  const core::Timestamp t1 = kRightEcho;
  const double stop_at_creep = p.obstacle_margin_m + 0.2 * p.obstacle_latency_s;
  EXPECT_FALSE(a.echo_in_path(kRight, 0.55, p.obstacle_margin_m, 0.0, t1));
  EXPECT_TRUE(a.echo_in_path(kRight, 0.55, stop_at_creep, 0.2, t1));
  // Farther out than the creep's stopping travel it is still explained away.
  a.look(2, kRight, true, 0.65, ClosedLoop::stamp(1.55));
  EXPECT_FALSE(a.echo_in_path(kRight, 0.65, stop_at_creep, 0.2, ClosedLoop::stamp(1.55)));
}

namespace {
// The robot's turn back to her after the first pass's release, stepping the
// loop one control period at a time.
struct TurnBack {
  double bearing_at_release_rad = 0.0;  ///< her measured bearing when the pass released
  double swing_past_rad = 0.0;          ///< the most her bearing went past the axis after that
  double peak_turn_rad_s = 0.0;         ///< the largest |w| after the release
  double min_clearance_m = INFINITY;    ///< robot centre to the pillar's surface, the whole run
  double final_x_m = 0.0;
  bool released = false;
};

TurnBack turn_back_after_pass(LoopSetup setup, plant::Person person, const PersonMotion& motion,
                              double seconds) {
  ClosedLoop loop(setup, Pose2{}, person);
  TurnBack tb;
  bool passing = false;
  const double chunk = 1.0 / setup.servo.rate_hz;
  for (double t = 0.0; t < seconds; t += chunk) {
    tb.min_clearance_m = std::min(tb.min_clearance_m, loop.run(chunk, motion).min_clearance_m);
    const StepOutput& o = loop.last_output();
    const bool now_passing = o.avoidance.passing_side != 0 || o.avoidance.turn_away_from != 0;
    if (passing && !now_passing && !tb.released) {
      tb.released = true;
      tb.bearing_at_release_rad = o.errors.bearing_rad;
    }
    passing = now_passing;
    if (tb.released && o.stop_reason == StopReason::kNone) {
      const double past = -std::copysign(1.0, tb.bearing_at_release_rad) * o.errors.bearing_rad;
      tb.swing_past_rad = std::max(tb.swing_past_rad, past);
      tb.peak_turn_rad_s = std::max(tb.peak_turn_rad_s, std::abs(o.twist.angular_rad_s));
    }
  }
  tb.final_x_m = loop.robot().x_m;
  std::printf("turn back: bearing at release %.3f rad, swing past %.3f rad, peak turn %.2f rad/s\n",
              tb.bearing_at_release_rad, tb.swing_past_rad, tb.peak_turn_rad_s);
  return tb;
}
}  // namespace

TEST(ObstacleSteering, the_turn_back_after_a_pass_brakes_to_her_bearing) {
  // pillar_left_of_the_line_is_passed_instead_of_waited_at's walk: the robot
  // turned away to the right and passed the pillar; at the release she is
  // 0.5 rad to the left, where the law's turn saturates. Uncapped, the robot
  // swung a quarter radian past her (pillar seed 2: past her box's far side,
  // lost); braking to her bearing, it stops turning on her.
  LoopSetup setup = three_sensors();
  setup.pillars = {{4.5, 0.6, 0.15}};
  const TurnBack braked = turn_back_after_pass(setup, plant::Person{2.0, 0.0}, walk_straight(0.5), 30.0);
  ASSERT_TRUE(braked.released);
  EXPECT_LT(braked.bearing_at_release_rad, -0.3);  // far off-axis, to the left
  EXPECT_LT(braked.swing_past_rad, 0.02);
  EXPECT_GE(braked.min_clearance_m, 0.3);
  EXPECT_GT(braked.final_x_m, 4.5 + 1.0);  // past the pillar, following on

  LoopSetup uncapped = setup;
  uncapped.servo.avoid_turn_back_braking = 0.0;
  const TurnBack swung = turn_back_after_pass(uncapped, plant::Person{2.0, 0.0}, walk_straight(0.5), 30.0);
  ASSERT_TRUE(swung.released);
  EXPECT_GT(swung.swing_past_rad, 0.15);
  EXPECT_GT(swung.peak_turn_rad_s, braked.peak_turn_rad_s);
}

TEST(ObstacleSteering,
     a_corner_that_left_the_side_beam_is_not_passed_inside_the_margin_when_out_of_every_beam) {
  // The blind wedge (corner seed 2 with the trail drive, session 18: 0.481 m).
  // A corner (a thin pillar 0.6 m away, 45 deg right) is in the right beam
  // while the search turns left in place; it leaves the beam through its
  // outer edge (55 deg). She is seen again 16 deg left of the start, where
  // the corner lies 61 deg right, outside every beam, and the law drives
  // straight at her: that passes it 0.6 sin 61 - 0.03 = 0.49 m beside the
  // line, inside the margin. Nothing sees it there, and no pass was on (a
  // search's turn); what remembers it is where it left the beam (the beam's
  // edge, in odometry). Without that memory the robot passed it at 0.489 m
  // (main before the marks were kept outside a pass); with it, the rules
  // turn away from it first (0.521 m).
  LoopSetup setup = three_sensors();
  setup.pillars = {{0.6 * std::cos(-45 * kDeg), 0.6 * std::sin(-45 * kDeg), 0.03}};
  setup.search_when_lost = core::Side::kLeft;
  setup.hidden_from_s = 0.0;
  setup.hidden_until_s = 0.7;
  const plant::Person her{3.5 * std::cos(15 * kDeg), 3.5 * std::sin(15 * kDeg)};
  ClosedLoop loop(setup, Pose2{}, her);
  (void)loop.run(setup.hidden_until_s, stand_still());
  EXPECT_NEAR(loop.robot().x_m, 0.0, 1e-9);    // the search turned in place ...
  EXPECT_GT(loop.robot().yaw_rad, 12 * kDeg);  // ... past where the corner left the beam
  const LoopTrace t = loop.run(10.0, stand_still());
  print("corner out of every beam", t, loop);
  EXPECT_EQ(loop.last_output().stop_reason, StopReason::kNone);  // following her
  EXPECT_NEAR(t.final_distance_m, 2.0, 0.1);                     // up to her, past the corner
  EXPECT_GE(t.min_clearance_m, setup.servo.obstacle_margin_m);
}
