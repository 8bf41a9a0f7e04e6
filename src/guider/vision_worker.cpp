// SPDX-License-Identifier: Apache-2.0
#include "guider/vision_worker.hpp"
#include "core/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace followd::guider {
namespace {

bool inside_image(const core::Box& b, const cv::Size& image) {
  const core::Point2 c = b.center();
  return c.x_px >= 0.0 && c.y_px >= 0.0 && c.x_px < image.width && c.y_px < image.height;
}

/// The side edge of the image `b` touches or crosses (within `margin_px`);
/// kUnknown for neither or both (a box wider than the image).
core::Side edge_side(const core::Box& b, const cv::Size& image, double margin_px) {
  if (!b.valid()) return core::Side::kUnknown;
  const bool left = b.x_px <= margin_px;
  const bool right = b.right_px() >= image.width - margin_px;
  if (left == right) return core::Side::kUnknown;
  return left ? core::Side::kLeft : core::Side::kRight;
}

}  // namespace

VisionWorker::VisionWorker(const GuiderParams& params, const core::CameraParams& camera, VisionParts parts)
    : params_(params), camera_(camera), parts_(parts) {
  people_.reserve(32);
}

Refusal VisionWorker::validate(const Command& c, State state) const {
  switch (c.kind) {
    case CommandKind::kStart:
      if (state == State::kEstop) return "E-STOP is latched: clear-estop first";
      if (c.has_box && !c.box.valid()) return "start: box must have finite numbers and a positive size";
      if (!c.has_box && parts_.detector == nullptr)
        return "start without a box needs a person detector, and none is configured";
      return nullptr;
    case CommandKind::kStop:
      if (state == State::kEstop) return "E-STOP is latched: clear-estop first";
      return nullptr;
    case CommandKind::kClearEstop:
      if (state != State::kEstop) return "clear-estop: no E-STOP is latched";
      return nullptr;
  }
  return "unknown command";
}

Refusal VisionWorker::command(const Command& c) {
  if (Refusal r = validate(c, state_)) return r;
  if (c.kind == CommandKind::kClearEstop) {
    ++out_.clear_seq;
    pending_.reset();
    enter(State::kStopped, "clear-estop command");
  } else {
    pending_ = c;
  }
  return nullptr;
}

void VisionWorker::enter(State to, const char* reason) {
  if (to == state_) return;
  (void)log_.push(Transition{frame_stamp_, frame_seq_, state_, to, reason});
  state_ = to;
  state_since_ = frame_stamp_;
  candidate_.reset();
  held_candidate_.reset();
  aim_.reset();
  confirmed_ = 0;
}

bool VisionWorker::start_tracking(const hal::Frame& frame, const core::Box& box, const char* reason) {
  if (!parts_.tracker.init(frame.image, box)) {
    enter(State::kStopped, "start: the tracker refused the box");
    return false;
  }
  if (parts_.loss != nullptr) parts_.loss->start(frame.image, box);
  tracker_heading_rad_ = heading_rad_;
  last_box_ = box;
  last_dx_px_ = 0.0;
  last_result_ = track::TrackResult{box, 1.0, 0.0, false};
  enter(State::kFollow, reason);
  return true;
}

VisionOutput VisionWorker::process(const hal::Frame& frame, const ServoReport& servo, core::Timestamp now) {
  frame_stamp_ = frame.stamp;
  frame_seq_ = frame.seq;
  heading_rad_ = servo.heading_rad;
  travel_m_ = servo.travel_m;
  search_extension_s_ = servo.search_extension_s;
  out_.search_ms = 0.0;
  if (!have_frame_) {
    have_frame_ = true;
    state_since_ = frame.stamp;
  }
  // A safety stop from the servo stage wins over everything, unless it is a
  // report from before our latest clear-estop reached the servo stage.
  if (servo.estop_latched && servo.clear_seq_applied == out_.clear_seq && state_ != State::kEstop) {
    pending_.reset();
    enter(State::kEstop, servo.stop_reason != nullptr ? servo.stop_reason : "servo safety stop");
  }

  if (pending_) {
    const Command c = *pending_;
    pending_.reset();
    if (c.kind == CommandKind::kStop) {
      enter(State::kStopped, "stop command");
    } else if (c.has_box) {
      (void)start_tracking(frame, c.box, "start command with a box");
    } else {
      enter(State::kAcquire, "start command: acquiring the person nearest the centre");
    }
  } else {
    switch (state_) {
      case State::kAcquire:
        acquire_step(frame);
        break;
      case State::kFollow:
        follow_step(frame);
        break;
      case State::kLost:
      case State::kSearch:
        lost_step(frame);
        break;
      case State::kIdle:
      case State::kStopped:
      case State::kEstop:
        break;
    }
  }

  core::Measurement& m = out_.measurement;
  m.capture_stamp = frame.stamp;
  m.frame_seq = frame.seq;
  m.search_side = side_;
  std::optional<core::Point2> candidate;
  m.candidate_is_aim = false;
  if (state_ == State::kLost || state_ == State::kSearch) {
    candidate = held_candidate(frame.image);
    if (!candidate) {
      candidate = aim_;
      m.candidate_is_aim = aim_.has_value();
    }
  }
  m.has_candidate = candidate.has_value();
  m.candidate = candidate.value_or(core::Point2{});
  switch (state_) {
    case State::kFollow:
      m.state = core::TargetState::kTracking;
      m.box = last_result_.box;
      m.peak = last_result_.peak;
      m.psr = last_result_.psr;
      break;
    case State::kLost:
    case State::kSearch:
      m.state = core::TargetState::kLost;
      m.box = last_box_;
      m.peak = last_result_.peak;
      m.psr = last_result_.psr;
      break;
    default:
      m = core::Measurement{};  // kNone: no box, side or candidate
      m.capture_stamp = frame.stamp;
      m.frame_seq = frame.seq;
  }
  out_.state = state_;
  out_.processed = now;
  return out_;
}

void VisionWorker::acquire_step(const hal::Frame& frame) {
  if (core::to_seconds(frame.stamp - state_since_) > params_.acquire_timeout_s) {
    enter(State::kStopped, "acquire timeout: no person confirmed in the frontal cone");
    return;
  }
  parts_.detector->detect(frame.image, people_);
  // Intrinsics scaled to the frame actually delivered (replays differ in size).
  const double scale = static_cast<double>(frame.image.cols) / camera_.width_px;
  const double fx = camera_.fx_px * scale;
  const double cx = camera_.cx_px * scale;
  const double cy = 0.5 * frame.image.rows;
  const double cone = std::tan(core::deg_to_rad(params_.acquire_cone_deg));
  const core::Box* best = nullptr;
  double best_d = 0.0;
  for (const core::Box& b : people_) {
    if (!b.valid()) continue;
    const core::Point2 c = b.center();
    if (std::abs(c.x_px - cx) > cone * fx) continue;  // outside the frontal cone
    const double d = std::hypot(c.x_px - cx, c.y_px - cy);
    if (best == nullptr || d < best_d) {
      best = &b;
      best_d = d;
    }
  }
  if (best == nullptr) {
    candidate_.reset();
    confirmed_ = 0;
    return;
  }
  if (candidate_ && core::iou(*candidate_, *best) >= params_.acquire_match_iou) {
    ++confirmed_;
  } else {
    confirmed_ = 1;
  }
  candidate_ = *best;
  if (confirmed_ >= params_.acquire_confirm_frames) {
    const core::Box target = *candidate_;
    (void)start_tracking(frame, target, "acquired: person confirmed over acquire_confirm_frames");
  }
}

void VisionWorker::follow_step(const hal::Frame& frame) {
  // The robot's rotation since the tracker's last frame moved the scene (the
  // tracker's ego_shift moves its window with it).
  parts_.tracker.camera_moved({heading_px(frame.image, heading_rad_ - tracker_heading_rad_), 0.0});
  tracker_heading_rad_ = heading_rad_;
  track::TrackResult r = parts_.tracker.update(frame.image);
  const cv::Size size = frame.image.size();
  const char* lost_reason = nullptr;
  if (parts_.loss != nullptr) {
    lost_reason = parts_.loss->judge(frame.image, r, frame.stamp, heading_px(frame.image), travel_m_);
    // Scale re-anchor: the loss judge's people detector measured the person
    // at another size than the tracker's box, consistently.
    if (lost_reason == nullptr) {
      if (const auto resized = parts_.loss->rescale_request();
          resized && parts_.tracker.rescale(frame.image, *resized)) {
        parts_.loss->rescaled(*resized);
        r.box = *resized;
      }
    }
  } else if (r.lost) {
    lost_reason = "tracker reports the target lost";
  } else if (!r.box.valid()) {
    lost_reason = "tracker returned an invalid box";
  } else if (!inside_image(r.box, size)) {
    lost_reason = "target box left the image";
  }
  last_result_ = r;
  if (lost_reason == nullptr) {
    last_dx_px_ = r.box.center().x_px - last_box_.center().x_px;
    last_box_ = r.box;
    return;
  }
  side_ = decide_side(r.box, size);
  lost_since_ = frame.stamp;
  heading_at_loss_rad_ = heading_rad_;
  enter(State::kLost, lost_reason);
}

void VisionWorker::lost_step(const hal::Frame& frame) {
  if (parts_.reacquirer != nullptr) {
    // Ego-motion: the robot's rotation since the loss moves the scene by
    // about fx * angle pixels (small-angle pinhole; turning left, CCW, moves
    // it right). The heading integrates the drive's measured yaw rate, which
    // is what the camera really did (the commanded rate leads it by the
    // drive's ramp and lag); the commanded one only where there is no feedback.
    const double ego_px = heading_px(frame.image, heading_rad_ - heading_at_loss_rad_);
    auto box = parts_.reacquirer->search(frame.image, core::to_seconds(frame.stamp - lost_since_), ego_px,
                                         travel_m_);
    out_.search_ms = parts_.reacquirer->last_search_ms();
    if (const auto c = parts_.reacquirer->pending_candidate(); c && !box)
      held_candidate_ = HeldCandidate{*c, frame.stamp, heading_px(frame.image)};
    aim_.reset();
    if (const auto a = parts_.reacquirer->search_aim(); a && !box && params_.search_face_aim) {
      // Beyond the image: its edge on that side, the turn goes that way.
      const cv::Mat& im = frame.image;
      aim_ = core::Point2{std::clamp(a->x_px, 0.0, static_cast<double>(std::max(0, im.cols - 1))),
                          std::clamp(a->y_px, 0.0, static_cast<double>(std::max(0, im.rows - 1)))};
    }
    if (box) {
      tracker_heading_rad_ = heading_rad_;  // the re-detector resumed the tracker on this frame
      last_box_ = *box;
      last_dx_px_ = 0.0;
      last_result_ = track::TrackResult{*box, last_result_.peak, last_result_.psr, false};
      enter(State::kFollow, "re-detected: candidate passed rules 1-3");
      return;
    }
  }
  const double lost_s = core::to_seconds(frame.stamp - lost_since_);
  const double timeout_s = params_.search_timeout_s + search_extension_s_;
  // A confirmation under way is not cut by the time-out: it ends within its
  // passes (adopted or dropped), at most search_confirm_grace_s later.
  const bool confirming = parts_.reacquirer != nullptr && parts_.reacquirer->confirming();
  if (lost_s > timeout_s && !(confirming && lost_s <= timeout_s + params_.search_confirm_grace_s)) {
    enter(State::kStopped, "search timeout: target not re-detected");
  } else if (state_ == State::kLost && lost_s > params_.lost_hold_s) {
    enter(State::kSearch,
          side_ == core::Side::kLeft ? "active search: turning left" : "active search: turning right");
  }
}

std::optional<core::Point2> VisionWorker::held_candidate(const cv::Mat& image) const noexcept {
  if (!held_candidate_ || core::to_seconds(frame_stamp_ - held_candidate_->seen) > params_.candidate_hold_s)
    return std::nullopt;
  // Turning left (CCW) since it was seen moved the scene, and it, right.
  core::Point2 c = held_candidate_->center;
  c.x_px += heading_px(image) - held_candidate_->heading_px;
  if (c.x_px < 0.0 || c.x_px >= image.cols) return std::nullopt;
  return c;
}

double VisionWorker::heading_px(const cv::Mat& image, double heading_rad) const noexcept {
  // Intrinsics scaled to the frame actually delivered (replays differ in size).
  return camera_.fx_px * static_cast<double>(image.cols) / camera_.width_px * heading_rad;
}

core::Side VisionWorker::decide_side(const core::Box& at_loss, const cv::Size& image) const {
  // A box at or over a side edge (on the loss frame, or the last one held):
  // the person went out there. The strongest evidence, and the one the
  // motion misses when the box stalled at the edge while the person walked
  // on (the simulator's quick scenario, 21.6 s: the robot turned right, the
  // person had left on the left).
  for (const core::Box& b : {at_loss, last_box_}) {
    const core::Side edge = edge_side(b, image, params_.side_edge_px);
    if (edge != core::Side::kUnknown) return edge;
  }
  // Then the re-detector's judgement (its smoothed motion and position).
  if (parts_.reacquirer != nullptr && parts_.reacquirer->search_side() != core::Side::kUnknown)
    return parts_.reacquirer->search_side();
  // Moving clearly sideways: that way. Otherwise the half it was last in.
  if (std::abs(last_dx_px_) > params_.side_velocity_px)
    return last_dx_px_ < 0.0 ? core::Side::kLeft : core::Side::kRight;
  return last_box_.center().x_px < 0.5 * image.width ? core::Side::kLeft : core::Side::kRight;
}

}  // namespace followd::guider
