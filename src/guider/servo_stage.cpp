// SPDX-License-Identifier: Apache-2.0
#include "guider/servo_stage.hpp"

#include <algorithm>

namespace followd::guider {

ServoStage::ServoStage(const GuiderParams& params, MotionLaw& law) : params_(params), law_(law) {}

void ServoStage::latch(const char* reason) noexcept {
  if (latched_) return;
  latched_ = true;
  latch_reason_ = reason;
}

ServoOutput ServoStage::tick(const ServoInput& in) noexcept {
  ServoOutput out;
  MotionInput m;
  m.now = in.now;
  m.ranges = in.ranges;

  if (release_protective_) {
    release_protective_ = false;
    m.clear_latch = true;
  }
  // Clear-estop travels with the vision output: act on it once.
  if (in.vision != nullptr && in.vision->clear_seq != report_.clear_seq_applied) {
    report_.clear_seq_applied = in.vision->clear_seq;
    latched_ = false;
    latch_reason_ = nullptr;
    consecutive_errors_ = 0;
    m.clear_latch = true;
  }

  // Drive health: a reported fault latches at once; bus errors after a run.
  const bool feedback_ok = in.feedback_status == hal::Status::kOk;
  const bool io_failed =
      (in.feedback_status != hal::Status::kOk && in.feedback_status != hal::Status::kNoData) ||
      (in.last_command_status != hal::Status::kOk && in.last_command_status != hal::Status::kNotActive);
  if (io_failed) {
    ++bus_errors_;
    if (++consecutive_errors_ >= params_.bus_error_limit) latch("drive bus errors");
  } else {
    consecutive_errors_ = 0;
  }
  if (feedback_ok && (in.feedback.left.fault || in.feedback.right.fault)) latch("drive fault");
  if (in.feedback_status == hal::Status::kDeviceFault) latch("drive fault");
  m.feedback = in.feedback;
  m.feedback_valid = feedback_ok;

  if (in.vision != nullptr) {
    m.target = in.vision->measurement;
    m.mode = mode_for(in.vision->state);
    if (!have_measurement_ || m.target.frame_seq != last_frame_seq_) {
      out.new_measurement = true;
      out.capture_to_command = in.now - m.target.capture_stamp;
    }
    have_measurement_ = true;
    last_frame_seq_ = m.target.frame_seq;
    out.frame_seq = m.target.frame_seq;
  }
  if (latched_) m.mode = MotionMode::kEstop;

  const MotionOutput law = law_.step(m);
  // Heading and travel: this tick's yaw rate and speed held since the
  // previous tick (the first tick only starts the clock; a gap over 0.5 s, a
  // stalled loop, is not extrapolated further).
  if (ticked_) {
    const double dt = std::clamp(core::to_seconds(in.now - last_tick_), 0.0, 0.5);
    report_.heading_rad += law.yaw_rate_rad_s * dt;
    report_.travel_m += law.speed_m_s * dt;
  }
  last_tick_ = in.now;
  ticked_ = true;
  out.twist = law.twist;
  out.wheels = law.wheels;
  out.mode = m.mode;
  // A protective stop that will be released is a hold, not an E-STOP: the
  // vision side keeps following (the law brakes the robot meanwhile).
  const bool resumable = law.latched && params_.protective_resume_s > 0.0;
  release_protective_ = !latched_ && resumable && protective_stop_clear(law, in.now);
  out.estop_latched = latched_ || (law.latched && !resumable);
  out.stop_reason = latched_ ? latch_reason_ : law.stop_reason;
  if (m.mode == MotionMode::kEstop && out.stop_reason == nullptr) out.stop_reason = "E-STOP";
  report_.estop_latched = out.estop_latched;
  report_.stop_reason = out.stop_reason;
  report_.search_extension_s = law.search_extension_s;
  return out;
}

bool ServoStage::protective_stop_clear(const MotionOutput& law, core::Timestamp now) noexcept {
  if (law.obstacle) {
    obstacle_clear_since_.reset();
    path_clear_since_.reset();
    return false;
  }
  // Outside the stop distance of a robot at rest is not gone: a wall the
  // robot braked in front of is there still, so that waits the long delay.
  // A path clear as far as a full-speed stop needs means the obstacle moved
  // off: the passer-by walked on (crossing: the robot stood 2 s after the
  // echo had left, the target 1 m further away).
  if (!obstacle_clear_since_) obstacle_clear_since_ = now;
  if (!law.path_clear) {
    path_clear_since_.reset();
  } else if (!path_clear_since_) {
    path_clear_since_ = now;
  }
  const bool clear_long = core::to_seconds(now - *obstacle_clear_since_) >= params_.protective_resume_s;
  const bool path_clear_long =
      path_clear_since_ && core::to_seconds(now - *path_clear_since_) >= params_.protective_resume_clear_s;
  // The wait is for a clear path that may be a missed ping; measured walking
  // off (every echo that blocked the path read farther since), the obstacle
  // is gone now. Standing on, the robot let the target walk out of the band
  // (crossing: 0.5 s more at rest, 1.3 s out of band on the restart).
  const bool walked_off = law.path_clear && law.moved_off;
  if (!clear_long && !path_clear_long && !walked_off) return false;
  obstacle_clear_since_.reset();
  path_clear_since_.reset();
  return true;
}

}  // namespace followd::guider
