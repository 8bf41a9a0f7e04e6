// SPDX-License-Identifier: Apache-2.0
// Safety in the loop and the controller's modes, stepping the Controller directly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "servo/controller.hpp"
#include "servo/testing/plant.hpp"

using namespace followd;
using namespace followd::servo;

namespace {

constexpr double kDt = 0.01;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

core::Timestamp at(double t_s) { return core::Timestamp{} + core::from_seconds(100.0 + t_s); }

// A perfect measurement of a person at (x, y) seen from the origin, captured at `t`.
core::Measurement seen(double x_m, double y_m, double t_s, std::uint64_t seq = 1) {
  const core::CameraParams cam;
  core::Measurement m;
  m.state = core::TargetState::kTracking;
  m.box = *plant::observe_box(Pose2{}, cam, plant::Person{x_m, y_m});
  m.capture_stamp = at(t_s);
  m.frame_seq = seq;
  m.peak = 0.8;
  return m;
}

struct Rig {
  ServoParams params{};
  Controller ctl{params, core::CameraParams{}, core::RobotParams{}};
  double t = 0.0;
  std::vector<core::RangeReading> ranges;

  explicit Rig(ServoParams p = {}) : params(p), ctl(p, core::CameraParams{}, core::RobotParams{}) {}

  StepOutput step(std::optional<core::Measurement> m, Intent intent = Intent::kFollow,
                  core::Side side = core::Side::kUnknown) {
    StepInput in;
    in.now = at(t);
    in.measurement = std::move(m);
    in.ranges = {ranges.data(), ranges.size()};
    in.intent = intent;
    in.search_side = side;
    t += kDt;
    return ctl.step(in);
  }
  // Follows a person 4 m ahead with fresh frames until moving at `v_min`.
  StepOutput drive_up(double v_min = 0.5) {
    StepOutput out;
    for (int i = 0; i < 500 && out.twist.linear_m_s < v_min; ++i) out = step(seen(4.0, 0.0, t));
    return out;
  }
};

bool finite(const StepOutput& o) {
  return std::isfinite(o.twist.linear_m_s) && std::isfinite(o.twist.angular_rad_s) &&
         std::isfinite(o.wheels.left_rad_s) && std::isfinite(o.wheels.right_rad_s);
}

}  // namespace

TEST(ServoSafety, stale_measurement_brakes_within_one_cycle) {
  Rig rig;
  StepOutput out = rig.drive_up();
  ASSERT_GE(out.twist.linear_m_s, 0.5);
  // The vision worker stalls: the last frame (captured now) keeps being offered.
  const core::Measurement last = seen(4.0, 0.0, rig.t);
  const double capture_t = rig.t;
  double v_prev = out.twist.linear_m_s;
  while (rig.t - capture_t <= rig.params.stale_timeout_s + 1e-9) {
    out = rig.step(last);
    ASSERT_EQ(out.stop_reason, StopReason::kNone);
    v_prev = out.twist.linear_m_s;
  }
  // First cycle past 0.5 s: stale, braking at the emergency rate already.
  out = rig.step(last);
  EXPECT_EQ(out.stop_reason, StopReason::kStaleMeasurement);
  EXPECT_TRUE(out.emergency);
  EXPECT_LT(out.twist.linear_m_s, v_prev);
  EXPECT_NEAR(v_prev - out.twist.linear_m_s, rig.params.emergency_decel_m_s2 * kDt, 1e-9);
  for (int i = 0; i < 100; ++i) out = rig.step(last);
  EXPECT_EQ(out.twist.linear_m_s, 0.0);
  EXPECT_EQ(out.wheels, core::WheelCommand{});
}

TEST(ServoSafety, obstacle_at_0_4m_latches_a_stop_until_cleared) {
  Rig rig;
  (void)rig.drive_up();
  // Stop distance at v >= 0 is at least the 0.5 m margin > 0.4 m.
  rig.ranges = {{0.4, true, at(rig.t), 0}};
  StepOutput out = rig.step(seen(4.0, 0.0, rig.t));
  EXPECT_EQ(out.stop_reason, StopReason::kProtectiveStop);
  EXPECT_TRUE(out.protective_stop_latched);
  EXPECT_TRUE(out.emergency);
  EXPECT_EQ(out.counters.protective_stops, 1u);
  // The obstacle goes, fresh target measurements keep coming: still stopped.
  rig.ranges = {{0.0, false, at(rig.t), 0}};
  for (int i = 0; i < 300; ++i) {
    rig.ranges[0].stamp = at(rig.t);
    out = rig.step(seen(4.0, 0.0, rig.t, 10 + static_cast<std::uint64_t>(i)));
    ASSERT_EQ(out.stop_reason, StopReason::kProtectiveStop);
  }
  EXPECT_EQ(out.twist, core::Twist{});
  rig.ctl.clear_protective_stop();
  out = rig.step(seen(4.0, 0.0, rig.t, 999));
  EXPECT_EQ(out.stop_reason, StopReason::kNone);
  EXPECT_FALSE(out.protective_stop_latched);
  EXPECT_GT(out.twist.linear_m_s, 0.0);
}

TEST(ServoSafety, turn_away_limit_is_where_the_targets_box_reaches_the_image_edge) {
  // Blocked by the right sonar (0.6 m: its beam's inner edge is in the path),
  // the target's box centred at x 600 px (bearing 0.56 rad, past the fixed
  // 0.4 rad limit): a box 40 px wide (whole in view up to 0.59 rad) is turned
  // on toward the image's right edge, one 112 px wide (whole in view up to
  // 0.53 rad: it crosses the edge) is turned back toward.
  constexpr double kDegree = std::numbers::pi / 180.0;
  ServoParams p;
  p.range_mounts = {RangeMount{0.0, 0.0, 0.0, 15 * kDegree}, RangeMount{0.0, 0.0, 40 * kDegree, 15 * kDegree},
                    RangeMount{0.0, 0.0, -40 * kDegree, 15 * kDegree}};
  const auto turn_with_box_width = [&](double width_px) {
    Rig rig(p);
    StepOutput out;
    for (int i = 0; i < 5; ++i) {
      rig.ranges = {{0.6, true, at(rig.t), 2}};
      core::Measurement m = seen(4.0, 0.0, rig.t, 1 + static_cast<std::uint64_t>(i));
      m.box.x_px = 600.0 - 0.5 * width_px;
      m.box.w_px = width_px;
      out = rig.step(m);
    }
    EXPECT_EQ(out.avoidance.turn_away_from, -1) << width_px;
    EXPECT_GT(out.errors.bearing_rad, rig.params.avoid_max_target_bearing_rad + 0.1) << width_px;
    return out.avoidance.w_rad_s;
  };
  EXPECT_GT(turn_with_box_width(40.0), 0.0);   // away from the right obstacle
  EXPECT_LT(turn_with_box_width(112.0), 0.0);  // back toward the target
}

TEST(ServoSafety, obstacle_stop_distance_grows_with_speed) {
  // At v = 1.5 m/s: 1.5 * 0.1 + 1.5^2 / (2 * 3) + 0.5 = 1.025 m, so 0.9 m
  // stops a fast robot while it would not stop a standing one (0.5 m).
  Rig fast;
  (void)fast.drive_up(1.45);
  fast.ranges = {{0.9, true, at(fast.t), 0}};
  EXPECT_EQ(fast.step(seen(4.0, 0.0, fast.t)).stop_reason, StopReason::kProtectiveStop);
  Rig still;
  still.ranges = {{0.9, true, at(0.0), 0}};
  EXPECT_FALSE(still.step(seen(4.0, 0.0, 0.0)).protective_stop_latched);
}

TEST(ServoSafety, stop_distance_counts_the_time_since_the_range_was_true) {
  // At v >= 1.45 m/s the stop distance is at most 1.025 m from a fresh
  // reading, so an echo at 1.1 m does not stop. The same echo 0.15 s old
  // (a sensor read once per round) was nearer by then: + v x 0.15 >= 0.22 m
  // is >= 1.21 m, so it stops; so does a fresh reading whose median lags
  // 0.15 s behind its stamp (range_median_lag_s, set from [range]).
  const auto stops_at_speed = [](ServoParams p, double age_s) {
    Rig rig(p);
    (void)rig.drive_up(1.45);
    rig.ranges = {{1.1, true, at(rig.t - age_s), 0}};
    return rig.step(seen(4.0, 0.0, rig.t)).stop_reason == StopReason::kProtectiveStop;
  };
  EXPECT_FALSE(stops_at_speed(ServoParams{}, 0.0));
  EXPECT_TRUE(stops_at_speed(ServoParams{}, 0.15));
  ServoParams lagging;
  lagging.range_median_lag_s = 0.15;
  EXPECT_TRUE(stops_at_speed(lagging, 0.0));
}

namespace {
// Three sensors as in the default layout (front, 40 deg left, 40 deg
// right, 30 deg beams) and one looking straight to the right.
ServoParams with_side_sensors() {
  ServoParams p;
  const double deg = std::numbers::pi / 180.0;
  p.range_mounts = {{0.0, 0.0, 0.0, 15 * deg},
                    {0.0, 0.0, 40 * deg, 15 * deg},
                    {0.0, 0.0, -40 * deg, 15 * deg},
                    {0.0, 0.0, -90 * deg, 15 * deg}};
  return p;
}
}  // namespace

TEST(ServoSafety, echo_of_a_side_sensor_stops_when_it_can_lie_in_the_path) {
  // The pillar scenario's collision: a pillar 0.45 m away at 34 deg right,
  // outside the front beam, inside the path of a 0.6 m wide robot. The
  // right sensor's echo stops the robot (0.45 m at 25 deg: 0.41 ahead,
  // 0.19 right of the centre line, inside the 0.5 m margin and 0.35 m).
  Rig rig(with_side_sensors());
  (void)rig.drive_up();
  rig.ranges = {{0.45, true, at(rig.t), 2}};
  const StepOutput out = rig.step(seen(4.0, 0.0, rig.t));
  EXPECT_EQ(out.stop_reason, StopReason::kProtectiveStop);
  EXPECT_TRUE(out.protective_stop_latched);
}

TEST(ServoSafety, echo_beside_the_path_does_not_stop) {
  // The same echo from the sensor looking straight right: a wall beside the
  // robot (0.43 m or more from the centre line), not in its path.
  Rig rig(with_side_sensors());
  rig.ranges = {{0.45, true, at(0.0), 3}};
  EXPECT_FALSE(rig.step(seen(4.0, 0.0, 0.0)).protective_stop_latched);
  // Without the mounting (every sensor taken as looking ahead) it would stop.
  Rig unmounted;
  unmounted.ranges = {{0.45, true, at(0.0), 3}};
  EXPECT_TRUE(unmounted.step(seen(4.0, 0.0, 0.0)).protective_stop_latched);
}

TEST(ServoSafety, echo_of_the_front_sensor_counts_from_anywhere_in_its_beam) {
  // An echo at range r may come from the beam's edge (15 deg), r cos 15 deg
  // ahead: 0.51 m is 0.493 m ahead there, inside a 0.5 m stop distance;
  // 0.52 m is 0.502 m, outside.
  const RangeMount front{};
  EXPECT_TRUE(echo_in_path(front, 0.49, 0.5, 0.35));
  EXPECT_TRUE(echo_in_path(front, 0.51, 0.5, 0.35));
  EXPECT_FALSE(echo_in_path(front, 0.52, 0.5, 0.35));
  // Looking backwards: nothing ahead.
  const RangeMount back{0.0, 0.0, std::numbers::pi, 0.26};
  EXPECT_FALSE(echo_in_path(back, 0.1, 0.5, 0.35));
}

TEST(ServoSafety, nan_in_any_input_never_reaches_the_wheels) {
  Rig rig;
  (void)rig.drive_up();
  const auto check = [&](StepInput in, const char* what) {
    in.now = at(rig.t);
    rig.t += kDt;
    const StepOutput out = rig.ctl.step(in);
    EXPECT_TRUE(finite(out)) << what;
    return out;
  };
  const std::uint64_t ignored_before = rig.step(seen(4.0, 0.0, rig.t)).counters.ignored_measurements;
  for (int field = 0; field < 4; ++field) {
    core::Measurement m = seen(4.0, 0.0, rig.t);
    double* f[] = {&m.box.x_px, &m.box.y_px, &m.box.w_px, &m.box.h_px};
    *f[field] = kNaN;
    StepInput in;
    in.measurement = m;
    in.intent = Intent::kFollow;
    check(in, "box");
    *f[field] = std::numeric_limits<double>::infinity();
    in.measurement = m;
    check(in, "box inf");
  }
  StepInput in;
  in.intent = Intent::kFollow;
  in.measurement = seen(4.0, 0.0, rig.t);
  const core::RangeReading bad_range{kNaN, true, at(rig.t), 0};
  in.ranges = {&bad_range, 1};
  in.drive_feedback = core::Twist{kNaN, 0.0};
  in.ego_motion = core::Twist{0.0, kNaN};
  const StepOutput out = check(in, "range, feedback, ego-motion");
  EXPECT_EQ(out.counters.ignored_measurements, ignored_before + 8);
  EXPECT_GE(out.counters.ignored_ranges, 1u);
  EXPECT_GE(out.counters.ignored_feedback, 1u);
  EXPECT_EQ(out.stop_reason, StopReason::kNone);  // the good measurement still drives
}

TEST(ServoSafety, absurd_inputs_are_ignored_and_counted) {
  Rig rig;
  core::Measurement huge = seen(4.0, 0.0, 0.0);
  huge.box.w_px = 1e6;  // wider than 4 images
  StepOutput out = rig.step(huge);
  EXPECT_EQ(out.stop_reason, StopReason::kNoMeasurement);
  EXPECT_EQ(out.counters.ignored_measurements, 1u);
  core::Measurement future = seen(4.0, 0.0, 5.0);  // captured 5 s in the future
  out = rig.step(future);
  EXPECT_EQ(out.counters.ignored_measurements, 2u);
  rig.ranges = {{-1.0, true, at(rig.t), 0}, {100.0, true, at(rig.t), 1}};
  out = rig.step(std::nullopt);
  EXPECT_EQ(out.counters.ignored_ranges, 2u);
  EXPECT_EQ(out.twist, core::Twist{});
}

TEST(ServoSafety, search_turns_toward_the_given_side_then_stops_after_timeout) {
  for (const core::Side side : {core::Side::kLeft, core::Side::kRight}) {
    Rig rig;
    StepOutput out;
    for (int i = 0; i < 200; ++i) out = rig.step(std::nullopt, Intent::kSearch, side);
    EXPECT_EQ(out.mode, Mode::kSearching);
    EXPECT_EQ(out.twist.linear_m_s, 0.0);
    // Left is counter-clockwise: w > 0, at the bounded search rate.
    const double expected_w =
        side == core::Side::kLeft ? rig.params.search_rate_rad_s : -rig.params.search_rate_rad_s;
    EXPECT_NEAR(out.twist.angular_rad_s, expected_w, 1e-9);
    EXPECT_LT(out.wheels.left_rad_s * out.wheels.right_rad_s, 0.0);  // in place
    while (rig.t < rig.params.search_timeout_s + 0.01) {
      out = rig.step(std::nullopt, Intent::kSearch, side);
      ASSERT_LE(std::abs(out.twist.angular_rad_s), rig.params.search_rate_rad_s + 1e-9);
    }
    EXPECT_EQ(out.stop_reason, StopReason::kSearchTimeout);
    for (int i = 0; i < 200; ++i) out = rig.step(std::nullopt, Intent::kSearch, side);
    EXPECT_EQ(out.stop_reason, StopReason::kSearchTimeout);
    EXPECT_EQ(out.twist, core::Twist{});
  }
}

TEST(ServoSafety, protective_stop_lets_a_search_turn_in_place_but_not_drive) {
  // Driving at >= 0.5 m/s, a wall 0.4 m ahead (inside the 0.5 m margin at
  // any speed) and the target lost: v brakes at the emergency rate (3 m/s^2:
  // 0.03 m/s per 10 ms step), the search turns at its bounded rate; back to
  // following, v stays at zero.
  Rig rig;
  const double v0 = rig.drive_up().twist.linear_m_s;
  ASSERT_GE(v0, 0.5);
  rig.ranges = {{0.4, true, at(rig.t), 0}};
  StepOutput out = rig.step(std::nullopt, Intent::kSearch, core::Side::kLeft);
  EXPECT_TRUE(out.protective_stop_latched);
  EXPECT_EQ(out.stop_reason, StopReason::kProtectiveStop);
  EXPECT_NEAR(out.twist.linear_m_s, v0 - rig.params.emergency_decel_m_s2 * kDt, 1e-9);
  for (int i = 0; i < 300; ++i) {
    rig.ranges[0].stamp = at(rig.t);
    out = rig.step(std::nullopt, Intent::kSearch, core::Side::kLeft);
  }
  EXPECT_EQ(out.mode, Mode::kSearching);
  EXPECT_TRUE(out.protective_stop_latched);
  EXPECT_EQ(out.twist.linear_m_s, 0.0);
  EXPECT_NEAR(out.twist.angular_rad_s, rig.params.search_rate_rad_s, 1e-9);
  for (int i = 0; i < 300; ++i) {
    rig.ranges[0].stamp = at(rig.t);
    out = rig.step(seen(4.0, 1.0, rig.t, 100 + static_cast<std::uint64_t>(i)));
  }
  EXPECT_EQ(out.stop_reason, StopReason::kProtectiveStop);
  EXPECT_EQ(out.twist.linear_m_s, 0.0);
}

TEST(ServoSafety, protective_stop_in_follow_turns_in_place_toward_the_target_but_does_not_drive) {
  // Driving at >= 0.5 m/s toward a person 4 m ahead, a wall 0.4 m ahead
  // latches the stop; the person walks to the left (y 1 m: bearing 14 deg).
  // v brakes at the emergency rate to zero and stays there; the law turns
  // the robot left, toward the person, instead of watching them walk out of
  // the image (the corner scenario). A stale measurement stops the turn.
  Rig rig;
  const double v0 = rig.drive_up().twist.linear_m_s;
  ASSERT_GE(v0, 0.5);
  rig.ranges = {{0.4, true, at(rig.t), 0}};
  StepOutput out = rig.step(seen(4.0, 1.0, rig.t, 50));
  EXPECT_TRUE(out.protective_stop_latched);
  EXPECT_EQ(out.stop_reason, StopReason::kProtectiveStop);
  EXPECT_NEAR(out.twist.linear_m_s, v0 - rig.params.emergency_decel_m_s2 * kDt, 1e-9);
  double w_max = 0.0;
  for (int i = 0; i < 100; ++i) {
    rig.ranges[0].stamp = at(rig.t);
    out = rig.step(seen(4.0, 1.0, rig.t, 100 + static_cast<std::uint64_t>(i)));
    w_max = std::max(w_max, out.twist.angular_rad_s);
  }
  EXPECT_EQ(out.stop_reason, StopReason::kProtectiveStop);
  EXPECT_TRUE(out.protective_stop_latched);
  EXPECT_EQ(out.twist.linear_m_s, 0.0);
  EXPECT_GT(w_max, 0.1);  // left, toward the person
  const core::Measurement last = seen(4.0, 1.0, rig.t, 999);
  const double captured = rig.t;
  while (rig.t - captured <= rig.params.stale_timeout_s + 0.5) {
    rig.ranges[0].stamp = at(rig.t);
    out = rig.step(last);
  }
  EXPECT_EQ(out.twist, core::Twist{});
}

TEST(ServoSafety, search_without_a_side_turns_where_the_target_was_last_seen) {
  Rig rig;
  (void)rig.step(seen(4.0, -1.0, 0.0));  // person to the right (y < 0)
  StepOutput out;
  for (int i = 0; i < 100; ++i) out = rig.step(std::nullopt, Intent::kSearch);
  EXPECT_LT(out.twist.angular_rad_s, 0.0);
}

namespace {
// The vision worker's output while lost with a re-detection candidate being
// confirmed at pixel column `x_px` (mid-height), captured at `t_s`.
core::Measurement lost_with_candidate(double x_px, double t_s, std::uint64_t seq) {
  core::Measurement m;
  m.state = core::TargetState::kLost;
  m.search_side = core::Side::kLeft;
  m.has_candidate = true;
  m.candidate = {x_px, 240.0};
  m.capture_stamp = at(t_s);
  m.frame_seq = seq;
  return m;
}
}  // namespace

TEST(ServoSafety, search_faces_a_pending_candidate_in_place_instead_of_sweeping_it_away) {
  // Searching left at the search rate; the re-detector is confirming a
  // candidate right of the centre (x 500: bearing 0.38 rad). The robot turns
  // right, toward it, no faster than the search rate, and never drives; a
  // candidate on the optical axis stops the turn; once the candidate's
  // frames stop coming (stale) the sweep to the left resumes.
  Rig rig;
  StepOutput out;
  for (int i = 0; i < 200; ++i) out = rig.step(std::nullopt, Intent::kSearch, core::Side::kLeft);
  ASSERT_NEAR(out.twist.angular_rad_s, rig.params.search_rate_rad_s, 1e-9);
  std::uint64_t seq = 1;
  for (int i = 0; i < 100; ++i) {
    out = rig.step(lost_with_candidate(500.0, rig.t, seq++), Intent::kSearch, core::Side::kLeft);
    ASSERT_EQ(out.mode, Mode::kSearching);
    ASSERT_EQ(out.twist.linear_m_s, 0.0);
    ASSERT_LE(std::abs(out.twist.angular_rad_s), rig.params.search_rate_rad_s + 1e-9);
  }
  EXPECT_NEAR(out.twist.angular_rad_s, -rig.params.search_rate_rad_s, 1e-9);  // clockwise: to the right
  EXPECT_LT(out.wheels.left_rad_s * out.wheels.right_rad_s, 0.0);             // in place
  const double centre_x = core::CameraParams{}.cx_px;
  for (int i = 0; i < 100; ++i)
    out = rig.step(lost_with_candidate(centre_x, rig.t, seq++), Intent::kSearch, core::Side::kLeft);
  EXPECT_EQ(out.twist, core::Twist{});
  const core::Measurement last = lost_with_candidate(centre_x, rig.t, seq++);
  for (int i = 0; i < 200; ++i) out = rig.step(last, Intent::kSearch, core::Side::kLeft);
  EXPECT_NEAR(out.twist.angular_rad_s, rig.params.search_rate_rad_s, 1e-9);
  EXPECT_EQ(out.stop_reason, StopReason::kNone);
}

TEST(ServoSafety, search_with_a_pending_candidate_still_times_out) {
  Rig rig;
  StepOutput out;
  std::uint64_t seq = 1;
  while (rig.t < rig.params.search_timeout_s + 0.01)
    out = rig.step(lost_with_candidate(500.0, rig.t, seq++), Intent::kSearch, core::Side::kLeft);
  EXPECT_EQ(out.stop_reason, StopReason::kSearchTimeout);
  for (int i = 0; i < 200; ++i)
    out = rig.step(lost_with_candidate(500.0, rig.t, seq++), Intent::kSearch, core::Side::kLeft);
  EXPECT_EQ(out.stop_reason, StopReason::kSearchTimeout);
  EXPECT_EQ(out.twist, core::Twist{});
}

TEST(ServoSafety, search_ignores_an_absurd_candidate) {
  Rig rig;
  StepOutput out;
  for (int i = 0; i < 200; ++i)
    out = rig.step(lost_with_candidate(kNaN, rig.t, static_cast<std::uint64_t>(i) + 1), Intent::kSearch,
                   core::Side::kLeft);
  EXPECT_EQ(out.counters.ignored_measurements, 200U);
  EXPECT_NEAR(out.twist.angular_rad_s, rig.params.search_rate_rad_s, 1e-9);  // the plain sweep
}

TEST(ServoSafety, e_stop_zeroes_the_wheels_at_once) {
  Rig rig;
  (void)rig.drive_up();
  const StepOutput out = rig.step(seen(4.0, 0.0, rig.t), Intent::kEStop);
  EXPECT_EQ(out.stop_reason, StopReason::kEStop);
  EXPECT_EQ(out.wheels, core::WheelCommand{});
}

TEST(ServoSafety, every_stop_has_a_reason) {
  Rig rig;
  EXPECT_EQ(rig.step(std::nullopt).stop_reason, StopReason::kNoMeasurement);
  core::Measurement lost = seen(4.0, 0.0, rig.t);
  lost.state = core::TargetState::kLost;
  EXPECT_EQ(rig.step(lost).stop_reason, StopReason::kTargetLost);
  EXPECT_EQ(rig.step(std::nullopt, Intent::kStop).stop_reason, StopReason::kGuiderStop);
  for (auto r : {StopReason::kNone, StopReason::kEStop, StopReason::kGuiderStop, StopReason::kProtectiveStop,
                 StopReason::kNoMeasurement, StopReason::kStaleMeasurement, StopReason::kTargetLost,
                 StopReason::kSearchTimeout, StopReason::kIllConditioned, StopReason::kInternalFault}) {
    EXPECT_NE(to_string(r), "unknown");
  }
}

TEST(ServoModes, box_cut_at_the_bottom_switches_to_close_range) {
  // At 1.5 m the feet of a 1.7 m person are below a 0.9 m camera's image.
  Rig rig;
  const StepOutput out = rig.step(seen(1.5, 0.0, 0.0));
  EXPECT_EQ(out.mode, Mode::kCloseRange);
  EXPECT_EQ(out.errors.depth_source, DepthSource::kBoxWidth);
  EXPECT_NEAR(out.errors.depth_m, 1.5, 0.01);  // width-based depth, W / (x_r - x_l)
  EXPECT_EQ(out.twist.linear_m_s, 0.0);        // too close, no reverse
}

TEST(ServoModes, reverse_only_when_configured) {
  ServoParams p;
  p.allow_reverse = true;
  Rig rig(p);
  StepOutput out;
  for (int i = 0; i < 50; ++i) out = rig.step(seen(1.5, 0.0, rig.t));
  EXPECT_LT(out.twist.linear_m_s, 0.0);
}

TEST(ServoModes, large_bearing_rotates_in_place) {
  // Person at 28 deg to the left (atan(2.1/4)) > 0.45 rad? No: 0.48 rad > 0.45.
  Rig rig;
  StepOutput out;
  for (int i = 0; i < 20; ++i) out = rig.step(seen(4.0, 2.1, rig.t));
  EXPECT_EQ(out.mode, Mode::kRotateInPlace);
  EXPECT_EQ(out.twist.linear_m_s, 0.0);
  EXPECT_GT(out.twist.angular_rad_s, 0.0);  // toward the left
}

TEST(ServoModes, fresh_consistent_ultrasonic_gives_the_depth) {
  Rig rig;
  // The echo from the person's near surface: 3.7 m + the half depth 0.2 m;
  // the box says 4.0 m: within 25 %.
  rig.ranges = {{3.7, true, at(0.0), 0}};
  StepOutput out = rig.step(seen(4.0, 0.0, 0.0));
  EXPECT_EQ(out.errors.depth_source, DepthSource::kUltrasonic);
  EXPECT_NEAR(out.errors.depth_m, 3.7 + rig.params.person_half_depth_m, 1e-9);
  Rig other;
  other.ranges = {{2.0, true, at(0.0), 0}};  // something else, nearer: not the target
  out = other.step(seen(4.0, 0.0, 0.0));
  EXPECT_EQ(out.errors.depth_source, DepthSource::kBoxHeight);
  EXPECT_NEAR(out.errors.depth_m, 4.0, 0.02);
}

TEST(ServoModes, ultrasonic_depth_is_to_the_persons_centre_behind_the_echoing_surface) {
  // The box depth and the follow distance mean the person's centre, the
  // echo comes from their near surface: the range plus person_half_depth_m,
  // so the robot standing where the box says 2.0 m holds still (it held
  // 2.0 m to the surface, ~2.2 m to the centre, before).
  for (const double half_depth : {0.0, 0.22}) {
    ServoParams p;
    p.person_half_depth_m = half_depth;
    Rig rig(p);
    rig.ranges = {{2.0 - half_depth, true, at(0.0), 0}};
    const StepOutput out = rig.step(seen(2.0, 0.0, 0.0));
    EXPECT_EQ(out.errors.depth_source, DepthSource::kUltrasonic);
    EXPECT_NEAR(out.errors.depth_m, 2.0, 1e-9) << "half depth " << half_depth;
    EXPECT_NEAR(out.errors.distance_error_m, 0.0, 1e-9);
  }
}

TEST(ServoModes, following_resumes_from_the_measured_speed_without_a_jump) {
  Rig rig;
  (void)rig.drive_up(0.8);
  // Lost for a moment (guider stops), the drive still rolls at 0.6 m/s.
  core::Measurement lost = seen(4.0, 0.0, rig.t);
  lost.state = core::TargetState::kLost;
  (void)rig.step(lost);
  StepInput in;
  in.now = at(rig.t);
  in.measurement = seen(4.0, 0.0, rig.t);
  in.drive_feedback = core::Twist{0.6, 0.0};
  in.intent = Intent::kFollow;
  const StepOutput out = rig.ctl.step(in);
  EXPECT_EQ(out.stop_reason, StopReason::kNone);
  // Continues from 0.6 m/s, at most one step of the acceleration limit away.
  EXPECT_NEAR(out.twist.linear_m_s, 0.6, rig.params.max_linear_accel_m_s2 * kDt + 1e-9);
  EXPECT_EQ(out.errors.integral_linear_m_s, 0.0);  // integrator reset on re-acquisition
}

namespace {

// Behind a person who keeps 2.5 m ahead (the error holds, so the integral
// grows to their speed), the front sonar reading `range` (no echo: nothing ahead).
// Returns the learnt linear integral part.
double follow_a_walking_person(Rig& rig, core::RangeReading range = {0.0, false, {}, 0}) {
  rig.ranges = {range};
  StepOutput out;
  for (int i = 0; i < 300; ++i) {
    rig.ranges[0].stamp = at(rig.t);
    out = rig.step(seen(2.5, 0.0, rig.t, 1 + static_cast<std::uint64_t>(i)));
  }
  return out.errors.integral_linear_m_s;
}

// `seconds` with the target lost (the guider's hold, then its search turn), the
// sonar still reading; every command drives nothing forward once braked.
void lose_the_target_for(Rig& rig, double seconds) {
  core::Measurement lost = seen(2.5, 0.0, rig.t, 5000);
  lost.state = core::TargetState::kLost;
  const int steps = static_cast<int>(std::lround(seconds / kDt));
  for (int i = 0; i < steps; ++i) {
    rig.ranges[0].stamp = at(rig.t);
    const StepOutput out = rig.step(lost, i < steps / 2 ? Intent::kStop : Intent::kSearch, core::Side::kLeft);
    ASSERT_EQ(out.errors.integral_linear_m_s, 0.0);  // held, never applied while lost
  }
}

StepOutput reacquire(Rig& rig) {
  rig.ranges[0].stamp = at(rig.t);
  return rig.step(seen(2.5, 0.0, rig.t, 9000));
}

}  // namespace

TEST(ServoModes, a_short_loss_keeps_the_persons_speed_in_the_integral) {
  Rig rig;
  const double learnt = follow_a_walking_person(rig);
  ASSERT_GT(learnt, 0.2);
  lose_the_target_for(rig, 0.4);
  const StepOutput out = reacquire(rig);
  EXPECT_EQ(out.stop_reason, StopReason::kNone);
  // Frozen through the loss (and the first frame back does not integrate).
  EXPECT_NEAR(out.errors.integral_linear_m_s, learnt, 1e-9);
}

TEST(ServoModes, a_loss_longer_than_the_hold_starts_the_integral_empty) {
  Rig rig;
  ASSERT_GT(follow_a_walking_person(rig), 0.2);
  lose_the_target_for(rig, rig.params.integral_hold_s + 0.2);
  EXPECT_EQ(reacquire(rig).errors.integral_linear_m_s, 0.0);
}

TEST(ServoModes, a_held_integral_is_dropped_when_an_echo_lies_inside_its_stop_distance) {
  // The robot has come to rest during the loss; an echo 0.55 m ahead is
  // outside the stop distance at rest (0.5 m: no latch) but inside the one
  // at the held speed (> 0.3 m/s: > 0.55 m), so the held speed is not used.
  Rig rig;
  ASSERT_GT(follow_a_walking_person(rig), 0.3);
  lose_the_target_for(rig, 1.2);
  rig.ranges[0] = {0.55, true, at(rig.t), 0};
  const StepOutput out = reacquire(rig);
  ASSERT_FALSE(out.protective_stop_latched);
  ASSERT_EQ(out.stop_reason, StopReason::kNone);
  EXPECT_EQ(out.errors.integral_linear_m_s, 0.0);
}

TEST(ServoModes, a_short_protective_stop_for_a_passer_by_keeps_the_integral) {
  Rig rig;
  const double learnt = follow_a_walking_person(rig);
  ASSERT_GT(learnt, 0.2);
  // A passer-by 0.4 m ahead latches the stop; the law turns in place, v held at 0.
  rig.ranges[0] = {0.4, true, at(rig.t), 0};
  StepOutput out;
  for (int i = 0; i < 50; ++i) {
    rig.ranges[0].stamp = at(rig.t);
    out = rig.step(seen(2.5, 0.0, rig.t, 3000 + static_cast<std::uint64_t>(i)));
    ASSERT_EQ(out.stop_reason, StopReason::kProtectiveStop);
  }
  // They walk off; the path is clear, the guider releases the stop.
  rig.ranges[0] = {0.0, false, at(rig.t), 0};
  for (int i = 0; i < 50; ++i) {
    rig.ranges[0].stamp = at(rig.t);
    out = rig.step(seen(2.5, 0.0, rig.t, 4000 + static_cast<std::uint64_t>(i)));
  }
  ASSERT_TRUE(out.path_clear);
  rig.ctl.clear_protective_stop();
  out = reacquire(rig);
  EXPECT_EQ(out.stop_reason, StopReason::kNone);
  EXPECT_NEAR(out.errors.integral_linear_m_s, learnt, 1e-9);
}

TEST(ServoModes, an_e_stop_drops_the_held_integral) {
  Rig rig;
  ASSERT_GT(follow_a_walking_person(rig), 0.2);
  rig.ranges[0].stamp = at(rig.t);
  (void)rig.step(seen(2.5, 0.0, rig.t, 7000), Intent::kEStop);
  EXPECT_EQ(reacquire(rig).errors.integral_linear_m_s, 0.0);
}

TEST(ServoModes, centred_person_at_the_follow_distance_is_in_the_dead_band) {
  // Desired box = the box of the assumed person at 2 m: no command at all.
  ServoParams p;
  core::CameraParams cam;
  // Whole person visible at 2 m: feet at 554 * 0.85 / 2 = 235 px below the
  // centre (< 239.5), head at 554 * 0.85 / 2 = 235 px above.
  cam.fx_px = cam.fy_px = 554.0;
  cam.mount_height_m = 0.85;
  Controller ctl(p, cam, core::RobotParams{});
  core::Measurement m;
  m.state = core::TargetState::kTracking;
  m.box = *plant::observe_box(Pose2{}, cam, plant::Person{2.0, 0.0});
  m.capture_stamp = at(0.0);
  StepInput in;
  in.now = at(0.0);
  in.measurement = m;
  in.intent = Intent::kFollow;
  const StepOutput out = ctl.step(in);
  EXPECT_EQ(out.mode, Mode::kFollowing);
  EXPECT_NEAR(out.errors.distance_error_m, 0.0, 1e-9);
  EXPECT_EQ(out.twist, core::Twist{});
  for (double e : out.errors.feature_error) EXPECT_NEAR(e, 0.0, 1e-12);
}
