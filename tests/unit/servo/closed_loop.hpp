// SPDX-License-Identifier: Apache-2.0
#pragma once
// Closed-loop harness: Controller + kinematic plant (servo/testing/plant.hpp).
// The camera samples at 30 Hz and the measurement arrives after a vision
// latency; the drive follows the command exactly (kinematic), and its
// feedback and the ego-motion are the command. SERVO_TRACE=1 in the
// environment prints the state every 0.1 s (for tuning, not for asserting).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "servo/controller.hpp"
#include "servo/diff_drive.hpp"
#include "servo/testing/plant.hpp"

namespace followd::servo::test {

struct LoopSetup {
  ServoParams servo{};
  core::CameraParams camera{};
  core::RobotParams robot{};
  double camera_rate_hz = 30.0;
  double vision_latency_s = 0.04;
  /// Obstacles the range sensors (servo.range_mounts) see, each read every
  /// step; none: no range input at all. (The camera sees through them.)
  std::vector<plant::Pillar> pillars;
  double sonar_max_m = 4.0;
  bool record_commands = false;  ///< keep every step's command in LoopTrace::commands
  /// As the guider's servo stage (guider.protective_resume_s): a protective
  /// stop is released once nothing has been inside the stop distance for
  /// this long; 0: it stays latched.
  double protective_resume_s = 0.0;
  /// As the guider: while the target is not in view, search toward this side
  /// (kUnknown: follow on, the servo stops for the lost target).
  core::Side search_when_lost = core::Side::kUnknown;
  bool target_hidden = false;        ///< the camera never sees the person (gone behind something)
  double hidden_from_s = INFINITY;   ///< the camera does not see the person from this time on ...
  double hidden_until_s = INFINITY;  ///< ... until this time
  /// While the person is not in view, each frame carries this candidate (as
  /// the vision worker's: a detection being confirmed, or, with `is_aim`,
  /// the re-acquirer's prediction where she should be).
  struct LostCandidate {
    core::Point2 px{};
    bool is_aim = false;
  };
  std::optional<LostCandidate> candidate_while_lost;
};

/// Every limit of the command shaping, asserted on every step.
class LimitChecker {
 public:
  explicit LimitChecker(const ServoParams& p) : p_(p) {}
  void check(const StepOutput& o, double dt, double max_wheel_rad_s) {
    const double tol = 1e-6;
    const double v = o.twist.linear_m_s;
    const double w = o.twist.angular_rad_s;
    ASSERT_TRUE(std::isfinite(v) && std::isfinite(w));
    ASSERT_LE(std::abs(v), p_.max_linear_m_s + tol);
    ASSERT_LE(std::abs(w), p_.max_angular_rad_s + tol);
    ASSERT_LE(std::abs(o.wheels.left_rad_s), max_wheel_rad_s + tol);
    ASSERT_LE(std::abs(o.wheels.right_rad_s), max_wheel_rad_s + tol);
    if (!p_.allow_reverse) {
      ASSERT_GE(v, -tol);
    }
    SCOPED_TRACE(::testing::Message() << "step " << checked_ << " v " << v << " w " << w << " mode "
                                      << to_string(o.mode) << " reason " << to_string(o.stop_reason)
                                      << " wheel_saturations " << o.counters.wheel_saturations);
    const double av = (v - v_) / dt;
    const double aw = (w - w_) / dt;
    // The one permitted exception: v and w, limited separately, crossed the
    // wheel limit and the output was scaled (counted). The wheel limit is the
    // hardware's and wins over the comfort limits for that step.
    const bool scaled = o.counters.wheel_saturations != wheel_saturations_;
    wheel_saturations_ = o.counters.wheel_saturations;
    if (scaled) {
      ++scaled_steps_;
    } else if (o.emergency) {
      ASSERT_LE(std::abs(av), p_.emergency_decel_m_s2 + tol);
      ASSERT_LE(std::abs(aw), p_.emergency_angular_decel_rad_s2 + tol);
    } else {
      const bool growing = std::abs(v) > std::abs(v_);
      ASSERT_LE(std::abs(av), (growing ? p_.max_linear_accel_m_s2 : p_.max_linear_decel_m_s2) + tol);
      ASSERT_LE(std::abs(aw), p_.max_angular_accel_rad_s2 + tol);
      if (!last_emergency_ && !last_scaled_) {
        ASSERT_LE(std::abs(av - av_) / dt, p_.max_linear_jerk_m_s3 + 1e-3);
        ASSERT_LE(std::abs(aw - aw_) / dt, p_.max_angular_jerk_rad_s3 + 1e-3);
      }
    }
    v_ = v;
    w_ = w;
    av_ = av;
    aw_ = aw;
    last_emergency_ = o.emergency;
    last_scaled_ = scaled;
    ++checked_;
  }
  [[nodiscard]] long checked() const { return checked_; }
  [[nodiscard]] long scaled_steps() const { return scaled_steps_; }

 private:
  ServoParams p_;
  double v_ = 0.0, w_ = 0.0, av_ = 0.0, aw_ = 0.0;
  bool last_emergency_ = false;
  bool last_scaled_ = false;
  std::uint64_t wheel_saturations_ = 0;
  long checked_ = 0;
  long scaled_steps_ = 0;
};

/// Person motion: called every step with the time and the person to move.
using PersonMotion = std::function<void(double t_s, double dt_s, plant::Person&)>;

struct LoopTrace {
  double min_distance_m = INFINITY;
  double max_distance_m = 0.0;
  double final_distance_m = 0.0;
  double final_center_px = 0.0;  ///< |box centre x - cx| of the true projected box
  double max_abs_bearing_rad = 0.0;
  long steps = 0;
  long stop_steps = 0;                ///< steps with a stop reason
  double min_clearance_m = INFINITY;  ///< robot centre to the nearest pillar's surface
  long avoiding_steps = 0;            ///< steps the command was bent by the obstacle steering
  double min_angular_rad_s = 0.0;     ///< most negative (rightward) turn command
  double max_angular_rad_s = 0.0;
  long echo_steps = 0;                ///< steps on which some sensor had an echo
  long latched_steps = 0;             ///< steps with the protective stop latched
  int turned_away_from = 0;           ///< the last side the avoidance turned away from (0 never)
  std::vector<core::Twist> commands;  ///< with LoopSetup::record_commands
};

class ClosedLoop {
 public:
  ClosedLoop(LoopSetup s, Pose2 robot, plant::Person person)
      : s_(s), ctl_(s.servo, s.camera, s.robot), robot_(robot), person_(person), limits_(s.servo) {}

  /// Runs `seconds`; distance/bearing statistics are taken from `measure_from_s` on.
  LoopTrace run(double seconds, const PersonMotion& motion, double measure_from_s = 0.0) {
    LoopTrace tr;
    const double dt = 1.0 / s_.servo.rate_hz;
    const long n = std::lround(seconds / dt);
    const double frame_dt = 1.0 / s_.camera_rate_hz;
    for (long i = 0; i < n; ++i, ++step_) {
      const double t = static_cast<double>(step_) * dt;
      // Capture a frame on the camera clock, deliver it after the latency.
      if (t + 1e-9 >= next_frame_s_) {
        pending_.push_back(capture(t));
        next_frame_s_ += frame_dt;
      }
      while (!pending_.empty() && t + 1e-9 >= core::to_seconds(pending_.front().capture_stamp - stamp(0.0)) +
                                                  s_.vision_latency_s) {
        delivered_ = pending_.front();
        pending_.pop_front();
      }
      StepInput in;
      in.now = stamp(t);
      in.measurement = delivered_;
      in.intent = Intent::kFollow;
      // Before the first frame there is nothing lost yet, unless she is never seen.
      const bool lost = delivered_ ? delivered_->state != core::TargetState::kTracking : hidden_at(0.0);
      if (s_.search_when_lost != core::Side::kUnknown && lost) {
        in.intent = Intent::kSearch;
        in.search_side = s_.search_when_lost;
      }
      in.drive_feedback = last_twist_;
      in.ego_motion = last_twist_;
      ranges_.clear();
      for (std::size_t k = 0; k < s_.servo.range_mounts.size() && !s_.pillars.empty(); ++k) {
        const auto r = plant::sonar_range(robot_, s_.servo.range_mounts[k], s_.pillars, s_.sonar_max_m);
        ranges_.push_back({r.value_or(0.0), r.has_value(), in.now, static_cast<std::uint8_t>(k)});
      }
      in.ranges = {ranges_.data(), ranges_.size()};
      const StepOutput out = ctl_.step(in);
      limits_.check(out, dt, s_.servo.max_wheel_rad_s);
      if (::testing::Test::HasFatalFailure()) return tr;
      if (out.stop_reason != StopReason::kNone) ++tr.stop_steps;
      if (out.avoidance.active()) ++tr.avoiding_steps;
      if (out.avoidance.turn_away_from != 0) tr.turned_away_from = out.avoidance.turn_away_from;
      if (out.protective_stop_latched) ++tr.latched_steps;
      clear_since_s_ = out.obstacle_inside ? t : clear_since_s_;
      if (out.protective_stop_latched && s_.protective_resume_s > 0.0 &&
          t - clear_since_s_ >= s_.protective_resume_s) {
        ctl_.clear_protective_stop();
        clear_since_s_ = t;
      }
      if (std::any_of(ranges_.begin(), ranges_.end(), [](const core::RangeReading& r) { return r.valid; }))
        ++tr.echo_steps;
      if (s_.record_commands) tr.commands.push_back(out.twist);
      tr.min_angular_rad_s = std::min(tr.min_angular_rad_s, out.twist.angular_rad_s);
      tr.max_angular_rad_s = std::max(tr.max_angular_rad_s, out.twist.angular_rad_s);
      if (!s_.pillars.empty())
        tr.min_clearance_m = std::min(tr.min_clearance_m, plant::pillar_clearance_m(robot_, s_.pillars));
      robot_ = integrate_odometry(robot_, out.twist, dt);
      last_twist_ = out.twist;
      motion(t, dt, person_);
      ++tr.steps;
      const double d = plant::camera_distance_m(robot_, s_.camera, person_);
      if (t >= measure_from_s) {
        tr.min_distance_m = std::min(tr.min_distance_m, d);
        tr.max_distance_m = std::max(tr.max_distance_m, d);
        tr.max_abs_bearing_rad =
            std::max(tr.max_abs_bearing_rad, std::abs(plant::bearing_rad(robot_, s_.camera, person_)));
      }
      tr.final_distance_m = d;
      if (std::getenv("SERVO_TRACE_RANGES") && !ranges_.empty()) {
        std::printf("t %.2f x %.2f y %.2f yaw %.3f v %.3f w %.3f cap %.2f away %d pass %d latched %d |", t,
                    robot_.x_m, robot_.y_m, robot_.yaw_rad, out.twist.linear_m_s, out.twist.angular_rad_s,
                    out.avoidance.speed_cap_m_s, out.avoidance.turn_away_from, out.avoidance.passing_side,
                    out.protective_stop_latched ? 1 : 0);
        for (const core::RangeReading& r : ranges_) std::printf(" %.2f", r.valid ? r.range_m : -1.0);
        std::printf("\n");
      }
      if (std::getenv("SERVO_TRACE") && step_ % 10 == 0) {
        std::printf("t %.2f d %.3f v %.3f w %.3f mode %s Z %.3f src %s bearing %.3f I %.3f\n", t, d,
                    out.twist.linear_m_s, out.twist.angular_rad_s, std::string(to_string(out.mode)).c_str(),
                    out.errors.depth_m, std::string(to_string(out.errors.depth_source)).c_str(),
                    out.errors.bearing_rad, out.errors.integral_linear_m_s);
      }
      last_out_ = out;
    }
    const auto box = plant::observe_box(robot_, s_.camera, person_);
    tr.final_center_px = box ? std::abs(box->center().x_px - s_.camera.cx_px) : INFINITY;
    return tr;
  }
  [[nodiscard]] const StepOutput& last_output() const { return last_out_; }
  [[nodiscard]] const Pose2& robot() const { return robot_; }
  [[nodiscard]] long limit_checks() const { return limits_.checked(); }
  [[nodiscard]] long wheel_scaled_steps() const { return limits_.scaled_steps(); }

  static core::Timestamp stamp(double t_s) {
    return core::Timestamp{} + core::from_seconds(1000.0 + t_s);  // away from the epoch
  }

 private:
  core::Measurement capture(double t) {
    core::Measurement m;
    m.capture_stamp = stamp(t);
    m.frame_seq = ++seq_;
    const bool hidden = hidden_at(t);
    const auto box = hidden ? std::nullopt : plant::observe_box(robot_, s_.camera, person_);
    if (box) {
      m.state = core::TargetState::kTracking;
      m.box = *box;
      m.peak = 0.8;
      m.psr = 12.0;
    } else {
      m.state = core::TargetState::kLost;
      if (s_.candidate_while_lost) {
        m.has_candidate = true;
        m.candidate = s_.candidate_while_lost->px;
        m.candidate_is_aim = s_.candidate_while_lost->is_aim;
      }
    }
    return m;
  }

  [[nodiscard]] bool hidden_at(double t) const {
    return s_.target_hidden || (t >= s_.hidden_from_s && t < s_.hidden_until_s);
  }

  LoopSetup s_;
  Controller ctl_;
  Pose2 robot_;
  plant::Person person_;
  LimitChecker limits_;
  long step_ = 0;
  std::uint64_t seq_ = 0;
  double next_frame_s_ = 0.0;
  std::deque<core::Measurement> pending_;  ///< captured, still in the vision worker
  std::optional<core::Measurement> delivered_;
  core::Twist last_twist_{};
  StepOutput last_out_{};
  std::vector<core::RangeReading> ranges_;
  double clear_since_s_ = 0.0;
};

/// A person walking straight along +x, speeding up at `accel` to `speed`.
inline PersonMotion walk_straight(double speed_m_s, double accel_m_s2 = 0.7) {
  return [=, v = 0.0](double, double dt, plant::Person& p) mutable {
    v = std::min(speed_m_s, v + accel_m_s2 * dt);
    p.x_m += v * dt;
  };
}

/// A person walking a circle of `radius` counter-clockwise, starting heading +x.
inline PersonMotion walk_circle(double speed_m_s, double radius_m, double accel_m_s2 = 0.7) {
  return [=, v = 0.0, heading = 0.0](double, double dt, plant::Person& p) mutable {
    v = std::min(speed_m_s, v + accel_m_s2 * dt);
    p.x_m += v * dt * std::cos(heading);
    p.y_m += v * dt * std::sin(heading);
    heading += v / radius_m * dt;
  };
}

inline PersonMotion stand_still() {
  return [](double, double, plant::Person&) {};
}

}  // namespace followd::servo::test
