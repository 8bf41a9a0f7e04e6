// SPDX-License-Identifier: Apache-2.0
#include "guider/servo_law.hpp"

#include "servo/diff_drive.hpp"

namespace followd::guider {
namespace {

servo::Intent intent_for(MotionMode m) noexcept {
  switch (m) {
    case MotionMode::kFollow:
      return servo::Intent::kFollow;
    case MotionMode::kSearch:
      return servo::Intent::kSearch;
    case MotionMode::kEstop:
      return servo::Intent::kEStop;
    case MotionMode::kHold:  // just lost: brake at the normal rate, no turn yet
    case MotionMode::kStop:
      return servo::Intent::kStop;
  }
  return servo::Intent::kEStop;
}

}  // namespace

MotionOutput ServoControllerLaw::step(const MotionInput& in) noexcept {
  if (in.clear_latch) controller_.clear_protective_stop();
  servo::StepInput s;
  s.now = in.now;
  s.intent = intent_for(in.mode);
  s.search_side = in.target.search_side;
  if (in.target.state != core::TargetState::kNone) s.measurement = in.target;
  s.ranges = in.ranges;
  if (in.feedback_valid)
    s.drive_feedback =
        servo::twist_from_wheels({in.feedback.left.velocity_rad_s, in.feedback.right.velocity_rad_s}, robot_);
  last_ = controller_.step(s);
  MotionOutput out;
  out.twist = last_.twist;
  out.yaw_rate_rad_s = s.drive_feedback ? s.drive_feedback->angular_rad_s : last_.twist.angular_rad_s;
  out.speed_m_s = s.drive_feedback ? s.drive_feedback->linear_m_s : last_.twist.linear_m_s;
  out.wheels = last_.wheels;
  out.latched = last_.protective_stop_latched;
  out.obstacle = last_.obstacle_inside;
  out.path_clear = last_.path_clear;
  out.moved_off = last_.moved_off;
  out.search_extension_s = last_.search_extension_s;
  // servo::to_string returns views of string literals: NUL-terminated, static.
  if (last_.stop_reason != servo::StopReason::kNone)
    out.stop_reason = servo::to_string(last_.stop_reason).data();
  return out;
}

}  // namespace followd::guider
