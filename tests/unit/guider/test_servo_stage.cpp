// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <string>

#include "fakes.hpp"
#include "guider/servo_law.hpp"
#include "guider/servo_stage.hpp"

namespace followd::guider {
namespace {

using std::chrono::milliseconds;
using testing::FakeLaw;

VisionOutput following(std::uint64_t seq, core::Timestamp capture) {
  VisionOutput v;
  v.state = State::kFollow;
  v.measurement.state = core::TargetState::kTracking;
  v.measurement.box = {300, 180, 40, 120};
  v.measurement.frame_seq = seq;
  v.measurement.capture_stamp = capture;
  return v;
}

ServoInput at(core::Timestamp now, const VisionOutput* v) {
  ServoInput in;
  in.now = now;
  in.vision = v;
  in.feedback_status = hal::Status::kOk;
  return in;
}

/// Ticks `stage` with one vision output and one fresh range reading: the
/// protective-stop tests' set-up. `input` carries anything else (feedback).
class RangeTicker {
 public:
  RangeTicker(ServoStage& stage, const VisionOutput& vision) : input(at({}, &vision)), stage_(stage) {}
  /// One tick at `ms` with the obstacle `range_m` ahead (`valid` false: no echo).
  ServoOutput tick(int ms, double range_m, bool valid = true) {
    input.now = core::from_ns(std::int64_t{ms} * 1'000'000);
    reading_ = {range_m, valid, input.now, 0};
    input.ranges = {&reading_, 1};
    return stage_.tick(input);
  }
  /// A tick every 10 ms from `from_ms` to `to_ms` (both included); the last output.
  ServoOutput ticks(int from_ms, int to_ms, double range_m, bool valid = true) {
    ServoOutput out;
    for (int ms = from_ms; ms <= to_ms; ms += 10) out = tick(ms, range_m, valid);
    return out;
  }
  ServoInput input;

 private:
  ServoStage& stage_;
  core::RangeReading reading_{};
};

constexpr double kInside = 0.3;  ///< inside any stop distance (FakeLaw's 0.5 m, the law's 0.5 m margin)
/// Outside the stop distance of the braked robot (FakeLaw's 0.5 m), inside
/// the full-speed one (FakeLaw's 1 m): a wall the robot stopped in front of.
constexpr double kOutside = 0.7;
constexpr double kClear = 3.0;  ///< the path clear: the obstacle moved off

TEST(ServoStage, maps_guider_states_to_motion_modes) {
  EXPECT_EQ(mode_for(State::kFollow), MotionMode::kFollow);
  EXPECT_EQ(mode_for(State::kLost), MotionMode::kHold);
  EXPECT_EQ(mode_for(State::kSearch), MotionMode::kSearch);
  EXPECT_EQ(mode_for(State::kEstop), MotionMode::kEstop);
  EXPECT_EQ(mode_for(State::kAcquire), MotionMode::kStop);
  EXPECT_EQ(mode_for(State::kIdle), MotionMode::kStop);
}

TEST(ServoStage, no_vision_output_yet_commands_stop) {
  GuiderParams p;
  FakeLaw law;
  ServoStage stage(p, law);
  const ServoOutput out = stage.tick(at(core::from_ns(0), nullptr));
  EXPECT_EQ(law.last.mode, MotionMode::kStop);
  EXPECT_EQ(out.wheels, (core::WheelCommand{0, 0}));
}

TEST(ServoStage, latency_is_measured_once_per_new_frame) {
  GuiderParams p;
  FakeLaw law;
  ServoStage stage(p, law);
  const core::Timestamp cap = core::from_ns(1'000'000'000);
  const VisionOutput v = following(5, cap);
  // Ticks at cap + 25 ms and + 35 ms act on the same frame: only the first
  // is "new", with latency 25 ms.
  const ServoOutput a = stage.tick(at(cap + milliseconds(25), &v));
  const ServoOutput b = stage.tick(at(cap + milliseconds(35), &v));
  EXPECT_TRUE(a.new_measurement);
  EXPECT_EQ(a.capture_to_command, milliseconds(25));
  EXPECT_FALSE(b.new_measurement);
  EXPECT_EQ(a.wheels, (core::WheelCommand{5, 5}));
  EXPECT_EQ(law.last.mode, MotionMode::kFollow);
}

TEST(ServoStage, drive_fault_latches_estop_until_clear_arrives_with_the_vision_output) {
  GuiderParams p;
  FakeLaw law;
  ServoStage stage(p, law);
  VisionOutput v = following(1, core::from_ns(0));
  ServoInput in = at(core::from_ns(10'000'000), &v);
  in.feedback.left.fault = true;
  ServoOutput out = stage.tick(in);
  EXPECT_TRUE(out.estop_latched);
  EXPECT_EQ(std::string(out.stop_reason), "drive fault");
  EXPECT_EQ(law.last.mode, MotionMode::kEstop);
  EXPECT_TRUE(stage.report().estop_latched);
  // Fault gone, but the latch holds...
  in.feedback.left.fault = false;
  EXPECT_TRUE(stage.tick(in).estop_latched);
  // ...until the vision side bumps clear_seq (operator's clear-estop).
  v.clear_seq = 1;
  v.state = State::kStopped;
  out = stage.tick(in);
  EXPECT_FALSE(out.estop_latched);
  EXPECT_TRUE(law.last.clear_latch);
  EXPECT_EQ(stage.report().clear_seq_applied, 1u);
}

TEST(ServoStage, repeated_bus_errors_latch_after_the_limit) {
  GuiderParams p;
  p.bus_error_limit = 3;
  FakeLaw law;
  ServoStage stage(p, law);
  const VisionOutput v = following(1, core::from_ns(0));
  ServoInput in = at(core::from_ns(0), &v);
  in.last_command_status = hal::Status::kBusError;
  EXPECT_FALSE(stage.tick(in).estop_latched);  // 1
  EXPECT_FALSE(stage.tick(in).estop_latched);  // 2
  in.last_command_status = hal::Status::kOk;
  EXPECT_FALSE(stage.tick(in).estop_latched);  // run broken: back to 0
  in.feedback_status = hal::Status::kTimeout;
  EXPECT_FALSE(stage.tick(in).estop_latched);  // 1
  EXPECT_FALSE(stage.tick(in).estop_latched);  // 2
  const ServoOutput out = stage.tick(in);      // 3 = limit
  EXPECT_TRUE(out.estop_latched);
  EXPECT_EQ(std::string(out.stop_reason), "drive bus errors");
  EXPECT_EQ(stage.bus_errors(), 5u);
}

TEST(ServoStage, law_latched_obstacle_stop_is_reported_back_as_estop_when_resume_is_off) {
  GuiderParams p;
  p.protective_resume_s = 0.0;
  FakeLaw law;
  ServoStage stage(p, law);
  const VisionOutput v = following(1, core::from_ns(0));
  const ServoOutput out = RangeTicker(stage, v).tick(0, kInside);
  EXPECT_TRUE(out.estop_latched);
  EXPECT_EQ(std::string(out.stop_reason), "obstacle");
  EXPECT_TRUE(stage.report().estop_latched);
}

TEST(ServoStage, protective_stop_is_released_once_the_obstacle_was_clear_for_protective_resume_s) {
  GuiderParams p;
  p.protective_resume_s = 2.0;
  FakeLaw law;
  ServoStage stage(p, law);
  const VisionOutput v = following(1, core::from_ns(0));
  RangeTicker r(stage, v);
  // A passer-by inside the stop distance: the law brakes (latched), but it
  // is a hold, not an E-STOP, so the vision side keeps its target.
  ServoOutput out = r.tick(0, kInside);
  EXPECT_TRUE(law.latched);
  EXPECT_FALSE(out.estop_latched);
  EXPECT_FALSE(stage.report().estop_latched);
  EXPECT_EQ(std::string(out.stop_reason), "obstacle");
  // Outside the stop distance at 1.0 s (but in the path: not moved off),
  // back at 2.5 s (outside for 1.5 s only: still held), outside again at
  // 3.0 s: released on the tick after 3.0 + 2.0 s.
  r.tick(500, kInside);
  r.ticks(1000, 2490, kOutside);
  r.tick(2500, kInside);
  r.ticks(3000, 4990, kOutside);
  EXPECT_TRUE(law.latched);
  r.tick(5000, kOutside);  // outside for 2.0 s: the release is asked for on the next tick
  EXPECT_TRUE(law.latched);
  out = r.tick(5010, kOutside);
  EXPECT_TRUE(law.last.clear_latch);
  EXPECT_FALSE(law.latched);
  EXPECT_EQ(out.wheels, (core::WheelCommand{5, 5}));  // following again
  EXPECT_EQ(out.stop_reason, nullptr);
}

TEST(ServoStage, protective_stop_is_released_sooner_once_the_obstacle_has_moved_off_the_path) {
  // A passer-by crossing close: once the path is clear as far as a stop from
  // full speed needs, the follow goes on after protective_resume_clear_s
  // (it waited protective_resume_s 2 s before, the target walking on).
  GuiderParams p;
  p.protective_resume_s = 2.0;
  p.protective_resume_clear_s = 0.5;
  FakeLaw law;
  ServoStage stage(p, law);
  const VisionOutput v = following(1, core::from_ns(0));
  RangeTicker r(stage, v);
  r.ticks(0, 300, kInside);
  // Walking off: first still in the path (outside the stop distance), then gone.
  r.ticks(310, 600, kOutside);
  r.ticks(610, 800, kClear);
  r.tick(810, kInside);  // back inside: both clocks start again
  r.ticks(820, 1000, kOutside);
  r.ticks(1010, 1500, kClear);
  EXPECT_TRUE(law.latched);  // clear for 0.49 s
  r.tick(1510, kClear);      // 0.5 s: the release is asked for on the next tick
  EXPECT_TRUE(law.latched);
  const ServoOutput out = r.tick(1520, kClear);
  EXPECT_TRUE(law.last.clear_latch);
  EXPECT_FALSE(law.latched);
  EXPECT_EQ(out.wheels, (core::WheelCommand{5, 5}));
}

bool held_by_protective_stop(const ServoOutput& out) {
  return out.stop_reason != nullptr && std::string(out.stop_reason) == "protective_stop";
}

/// servo::Controller behind the adapter with the default mounts (one sonar
/// straight ahead), stepped in kStop.
struct OneSonarLaw {
  /// A step at `ms` with a fresh reading (`valid` false: no echo).
  MotionOutput step_with(int ms, double range_m, bool valid = true) {
    reading = {range_m, valid, core::from_ns(std::int64_t{ms} * 1'000'000), 0};
    in.ranges = {&reading, 1};
    return step_at(ms);
  }
  /// A step at `ms` with the inputs as they are (the last reading ages).
  MotionOutput step_at(int ms) {
    in.now = core::from_ns(std::int64_t{ms} * 1'000'000);
    return law.step(in);
  }
  ServoControllerLaw law{servo::ServoParams{}, core::CameraParams{}, core::RobotParams{}};
  MotionInput in = [] {
    MotionInput m;
    m.mode = MotionMode::kStop;
    return m;
  }();
  core::RangeReading reading{};
};

TEST(ServoStage, a_stop_whose_echo_was_measured_walking_off_is_released_as_soon_as_the_path_is_clear) {
  // servo::Controller behind the stage (full-speed stop distance 1.025 m, at
  // rest the 0.5 m margin). A passer-by stepped in at 0.3 m; the sonar then
  // measures the nearest thing ahead at 1.1 m: the path is clear and what
  // blocked it walked off, so the follow goes on at once. The same clear
  // path from a ping with no echo (a missed wall?) waits
  // protective_resume_clear_s as before.
  GuiderParams p;
  p.protective_resume_s = 2.0;
  p.protective_resume_clear_s = 0.5;
  const VisionOutput v = following(1, core::from_ns(0));
  {
    ServoControllerLaw law(servo::ServoParams{}, core::CameraParams{}, core::RobotParams{});
    ServoStage stage(p, law);
    RangeTicker r(stage, v);
    EXPECT_TRUE(held_by_protective_stop(r.ticks(0, 100, kInside)));
    EXPECT_TRUE(held_by_protective_stop(r.tick(110, 1.1)));  // the release is asked for on the next tick
    EXPECT_FALSE(held_by_protective_stop(r.tick(120, 1.1)));
  }
  {
    ServoControllerLaw law(servo::ServoParams{}, core::CameraParams{}, core::RobotParams{});
    ServoStage stage(p, law);
    RangeTicker r(stage, v);
    EXPECT_TRUE(held_by_protective_stop(r.ticks(0, 100, kInside)));
    EXPECT_TRUE(held_by_protective_stop(r.ticks(110, 600, 0.0, false)));  // clear for 0.49 s
    EXPECT_FALSE(held_by_protective_stop(r.ticks(610, 620, 0.0, false)));
  }
}

TEST(ServoControllerLaw, reports_a_latching_echo_walked_off_only_when_measured_farther) {
  // moved_off_m 0.15.
  OneSonarLaw law;
  EXPECT_FALSE(law.step_with(0, 1.1).moved_off);  // not latched: nothing to walk off
  MotionOutput out = law.step_with(10, 0.3);
  EXPECT_TRUE(out.latched);
  EXPECT_FALSE(out.moved_off);
  out = law.step_with(20, 0.0, false);  // a ping with no echo: clear, but no evidence
  EXPECT_TRUE(out.path_clear);
  EXPECT_FALSE(out.moved_off);
  EXPECT_FALSE(law.step_with(30, 0.4).moved_off);  // still there (0.1 m farther: noise, a step)
  out = law.step_with(40, 0.8);  // farther, still in the path: walking off, the path not clear yet
  EXPECT_TRUE(out.moved_off);
  EXPECT_FALSE(out.path_clear);
  EXPECT_TRUE(law.step_with(50, 1.1).moved_off);
  EXPECT_TRUE(law.step_with(60, 1.1).latched);  // the controller only reports it: the guider releases
  // Released, latched again by something else at 0.35 m: the new latch's nearest.
  law.in.clear_latch = true;
  law.step_with(70, 1.1);
  law.in.clear_latch = false;
  out = law.step_with(80, 0.35);
  EXPECT_TRUE(out.latched);
  EXPECT_FALSE(law.step_with(90, 0.45).moved_off);
  EXPECT_TRUE(law.step_with(100, 0.55).moved_off);
}

TEST(ServoControllerLaw,
     reports_the_path_clear_only_beyond_the_full_speed_stop_distance_with_fresh_readings) {
  // servo::Controller: the full-speed stop distance is 1.5 * 0.1 + 1.5^2 / 6
  // + 0.5 = 1.025 m; at rest the stop distance is the 0.5 m margin.
  OneSonarLaw law;
  MotionOutput out = law.step_with(0, 0.3);
  EXPECT_TRUE(out.obstacle);
  EXPECT_FALSE(out.path_clear);
  out = law.step_with(10, 0.8);  // a wall the robot stopped in front of
  EXPECT_FALSE(out.obstacle);
  EXPECT_FALSE(out.path_clear);
  out = law.step_with(20, 1.1);
  EXPECT_TRUE(out.path_clear);
  // The same 1.1 m read 100 ms ago: the robot would have driven 0.15 m at
  // full speed since it was true (the stop distance counts the age).
  out = law.step_at(120);
  EXPECT_FALSE(out.path_clear);
  out = law.step_with(130, 0.0, false);  // no echo at all
  EXPECT_TRUE(out.path_clear);
  law.in.ranges = {};
  out = law.step_at(500);        // the last reading is 370 ms old
  EXPECT_FALSE(out.path_clear);  // no fresh reading is no evidence
  EXPECT_TRUE(out.latched);
}

TEST(ServoControllerLaw, reports_whether_the_obstacle_is_still_inside_while_latched) {
  // servo::Controller at rest: the stop distance is obstacle_margin_m (0.5 m).
  OneSonarLaw law;
  MotionOutput out = law.step_with(0, 0.3);
  EXPECT_TRUE(out.latched);
  EXPECT_TRUE(out.obstacle);
  out = law.step_with(10, 2.0);
  EXPECT_TRUE(out.latched);    // the latch holds...
  EXPECT_FALSE(out.obstacle);  // ...its cause is gone
}

TEST(ServoStage, protective_stop_is_not_released_while_the_stage_holds_a_drive_fault) {
  GuiderParams p;
  p.protective_resume_s = 1.0;
  FakeLaw law;
  ServoStage stage(p, law);
  const VisionOutput v = following(1, core::from_ns(0));
  RangeTicker r(stage, v);
  r.input.feedback.left.fault = true;
  EXPECT_TRUE(r.tick(0, kInside).estop_latched);
  r.input.feedback.left.fault = false;
  for (int ms = 10; ms <= 3000; ms += 10) EXPECT_TRUE(r.tick(ms, kClear).estop_latched);
  EXPECT_TRUE(law.latched);  // only clear-estop releases it
}

TEST(ServoStage, search_turns_in_place_while_a_wall_holds_the_protective_stop) {
  // The real law: the robot stopped with a wall 0.3 m ahead (inside the
  // 0.5 m margin), the target lost, the vision side searching to the left.
  // The stop is held (no release while the wall is there) and is not an
  // E-STOP, yet the search turns (the law's search rate, counter-clockwise)
  // without driving.
  GuiderParams p;
  ServoControllerLaw law(servo::ServoParams{}, core::CameraParams{}, core::RobotParams{});
  ServoStage stage(p, law);
  VisionOutput v;
  v.state = State::kSearch;
  v.measurement.state = core::TargetState::kLost;
  v.measurement.search_side = core::Side::kLeft;
  RangeTicker r(stage, v);
  r.input.feedback_status = hal::Status::kNoData;  // no encoders: the commanded twist is what moves
  const ServoOutput out = r.ticks(0, 3000, kInside);
  EXPECT_FALSE(out.estop_latched);
  EXPECT_EQ(std::string(out.stop_reason), "protective_stop");
  EXPECT_EQ(out.twist.linear_m_s, 0.0);
  EXPECT_NEAR(out.twist.angular_rad_s, servo::ServoParams{}.search_rate_rad_s, 1e-9);
}

/// Ticks `stage` at ticks first..last (10 ms apart) with one vision output and
/// the drive's feedback status (kOk: the law's measured rates count).
void tick_every_10ms(ServoStage& stage, const VisionOutput& vision, int first, int last,
                     hal::Status feedback) {
  for (int i = first; i <= last; ++i) {
    ServoInput in = at(core::from_ns(std::int64_t{i} * 10'000'000), &vision);
    in.feedback_status = feedback;
    (void)stage.tick(in);
  }
}

TEST(ServoStage, heading_integrates_the_measured_yaw_rate_else_the_commanded_one) {
  GuiderParams p;
  FakeLaw law;
  ServoStage stage(p, law);
  VisionOutput search;
  search.state = State::kSearch;
  search.measurement.state = core::TargetState::kLost;
  search.measurement.search_side = core::Side::kLeft;  // FakeLaw commands w = +0.5 rad/s
  law.measured_yaw_rate_rad_s = 0.3;                   // the drive lags the command
  // The first tick only starts the clock, then 100 x 10 ms at the measured 0.3 rad/s = 0.3 rad.
  tick_every_10ms(stage, search, 0, 100, hal::Status::kOk);
  EXPECT_NEAR(stage.report().heading_rad, 0.3, 1e-9);
  // Then 50 ticks without feedback: the commanded 0.5 rad/s, 50 x 10 ms = +0.25 rad.
  tick_every_10ms(stage, search, 101, 150, hal::Status::kNoData);
  EXPECT_NEAR(stage.report().heading_rad, 0.55, 1e-9);
}

TEST(ServoStage, travel_integrates_the_measured_speed_else_the_commanded_one) {
  GuiderParams p;
  FakeLaw law;
  ServoStage stage(p, law);
  VisionOutput follow;
  follow.state = State::kFollow;
  follow.measurement.state = core::TargetState::kTracking;  // FakeLaw commands v = 0.5 m/s
  law.measured_speed_m_s = 0.4;                             // the drive lags the command
  // The first tick only starts the clock, then 100 x 10 ms at the measured 0.4 m/s = 0.4 m.
  tick_every_10ms(stage, follow, 0, 100, hal::Status::kOk);
  EXPECT_NEAR(stage.report().travel_m, 0.4, 1e-9);
  // Then 50 ticks without feedback: the commanded 0.5 m/s, 50 x 10 ms = +0.25 m.
  tick_every_10ms(stage, follow, 101, 150, hal::Status::kNoData);
  EXPECT_NEAR(stage.report().travel_m, 0.65, 1e-9);
}

}  // namespace
}  // namespace followd::guider
