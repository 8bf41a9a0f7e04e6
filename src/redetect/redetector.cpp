// SPDX-License-Identifier: Apache-2.0
#include "redetect/redetector.hpp"

#include <algorithm>
#include <cmath>

namespace followd::redetect {

namespace {
using Clock = std::chrono::steady_clock;

double distance_px(core::Point2 a, core::Point2 b) noexcept {
  return std::hypot(a.x_px - b.x_px, a.y_px - b.y_px);
}
}  // namespace

Redetector::Redetector(const RedetectParams& params, Detector& detector, Appearance& appearance)
    : params_(params),
      detector_(detector),
      appearance_(appearance),
      loss_(params.loss),
      memory_(params.memory, appearance) {}

void Redetector::start(const cv::Mat& frame, const core::Box& box) {
  memory_.clear();
  loss_.reset();
  lost_ = false;
  side_ = core::Side::kUnknown;
  last_box_ = memory_box_ = box;
  velocity_x_px_ = 0.0;
  strips_.clear();
  pending_.reset();
  // The initial box is the user's (or the detector's) choice: trusted.
  memory_.observe(frame, box, true);
}

LossVerdict Redetector::on_tracking(const cv::Mat& frame, const track::TrackResult& result) {
  if (lost_) return {true, false, LossCause::kNone};
  const LossVerdict v = loss_.update(result, frame.size());
  if (v.lost) {
    // The side is judged on where the target was heading and where it was
    // last seen, so a box that left the image counts too.
    if (v.cause == LossCause::kLeftImage && result.box.valid()) {
      velocity_x_px_ = 0.7 * velocity_x_px_ + 0.3 * (result.box.center().x_px - last_box_.center().x_px);
    }
    on_loss(frame.size());
    return v;
  }
  velocity_x_px_ = 0.7 * velocity_x_px_ + 0.3 * (result.box.center().x_px - last_box_.center().x_px);
  last_box_ = result.box;
  memory_.observe(frame, result.box, v.confident);
  return v;
}

void Redetector::declare_lost(cv::Size frame_size) {
  if (!lost_) on_loss(frame_size);
}

void Redetector::on_loss(cv::Size frame_size) {
  lost_ = true;
  if (memory_.freeze()) memory_box_ = *memory_.frozen_box();
  const double w = static_cast<double>(frame_size.width);
  const double x = last_box_.center().x_px;
  // Near an edge the position decides; in the middle, the motion.
  if (x < 0.25 * w) {
    side_ = core::Side::kLeft;
  } else if (x > 0.75 * w) {
    side_ = core::Side::kRight;
  } else if (std::abs(velocity_x_px_) > 0.5) {
    side_ = velocity_x_px_ < 0.0 ? core::Side::kLeft : core::Side::kRight;
  } else {
    side_ = x < 0.5 * w ? core::Side::kLeft : core::Side::kRight;
  }
  strips_.clear();
  next_strip_ = 0;
  strip_width_px_ = 0.0;
  pending_.reset();
  confirmations_ = 0;
}

double Redetector::gate_radius_px(double h_px, double seconds_lost, double ego_px) const noexcept {
  const auto& r = params_.rules;
  return h_px * (r.gate_heights + r.gate_growth_heights_s * std::max(0.0, seconds_lost)) +
         r.gate_ego_gain * std::abs(ego_px);
}

void Redetector::plan_strips(cv::Size frame, core::Point2 gate_center, double radius, double h_px) {
  strips_.clear();
  next_strip_ = 0;
  const cv::Rect image(0, 0, frame.width, frame.height);
  const double half_w = radius + 0.5 * h_px;  // a person centred on the rim is still whole
  // People walk on the ground: the gate is flatter than it is wide.
  const double half_h = 0.75 * h_px + 0.25 * radius;
  const cv::Rect gate = cv::Rect(cv::Point(static_cast<int>(gate_center.x_px - half_w),
                                           static_cast<int>(gate_center.y_px - half_h)),
                                 cv::Point(static_cast<int>(gate_center.x_px + half_w),
                                           static_cast<int>(gate_center.y_px + half_h))) &
                        image;
  if (gate.empty()) return;
  if (strip_width_px_ <= 0.0) strip_width_px_ = gate.width;
  // Neighbouring strips overlap by a person's width so nobody is cut in two.
  const int overlap = static_cast<int>(0.5 * h_px);
  const int width = std::max(static_cast<int>(strip_width_px_), overlap + 1);
  for (int x = gate.x; x < gate.x + gate.width; x += width - overlap) {
    strips_.emplace_back(x, gate.y, std::min(width, gate.x + gate.width - x), gate.height);
    if (x + width >= gate.x + gate.width) break;
  }
  if (side_ == core::Side::kRight) std::reverse(strips_.begin(), strips_.end());
}

Redetector::Scored Redetector::relocate(const cv::Mat& frame, core::Point2 center, double h_px) const {
  // Eq. 26-27: the peak offset of the dense response over the (larger than
  // the box) sampling window moves the centre onto the target.
  Scored s{center, 0.0};
  for (std::int64_t i = 0; i < params_.rules.relocate_iterations; ++i) {
    const Probe p = appearance_.probe(frame, s.center, h_px);
    s.peak = p.peak;
    if (i + 1 < params_.rules.relocate_iterations) {
      s.center.x_px += p.offset_px.x_px;
      s.center.y_px += p.offset_px.y_px;
    }
  }
  return s;
}

std::optional<core::Box> Redetector::search(const cv::Mat& frame, double seconds_lost, double ego_px) {
  const auto t0 = Clock::now();
  pass_ = {};
  if (!lost_ || frame.empty()) return std::nullopt;
  const double h = memory_box_.h_px;
  const core::Point2 last = last_box_.center();
  const core::Point2 predicted{last.x_px + ego_px, last.y_px};
  const double radius = gate_radius_px(h, seconds_lost, ego_px);

  if (next_strip_ >= strips_.size()) plan_strips(frame.size(), predicted, radius, h);
  if (next_strip_ < strips_.size()) {
    pass_.strip = strips_[next_strip_++];
    detector_.detect(frame, {pass_.strip, h}, detections_);
  } else {
    detections_.clear();  // the gate is entirely outside the image
  }

  // Candidates: the detector's people of a plausible size, the predicted
  // centre itself (a target the detector misses, e.g. partly occluded or not
  // a whole person) and the candidate awaiting confirmation.
  Scored best{};
  bool any = false;
  const auto consider = [&](core::Point2 c) {
    const Scored s = relocate(frame, c, h);
    ++pass_.candidates;
    if (!any || s.peak > best.peak) best = s;
    any = true;
  };
  const double ratio = params_.rules.max_size_ratio;
  for (const auto& d : detections_) {
    const double r = d.box.h_px / h;
    if (r > ratio || r < 1.0 / ratio) continue;
    consider(d.box.center());
  }
  consider(predicted);
  if (pending_) consider(*pending_);

  // Rule 2 picks the best; rule 1 (eq. 23) and rule 3 (eq. 25) must hold for it.
  pass_.best_peak = best.peak;
  pass_.best_in_gate = distance_px(best.center, predicted) <= radius;
  pass_.accepted = pass_.best_in_gate && best.peak >= params_.rules.accept_threshold;
  std::optional<core::Box> found;
  if (pass_.accepted) {
    if (pending_ && distance_px(*pending_, best.center) <= params_.rules.confirm_px * h) {
      ++confirmations_;
    } else {
      confirmations_ = 1;
    }
    pending_ = best.center;
    if (confirmations_ >= params_.rules.confirm_passes) {
      const core::Box box = core::Box::from_center(best.center, memory_box_.w_px, h);
      if (appearance_.resume(frame, box)) {
        lost_ = false;
        loss_.reset();
        last_box_ = box;
        velocity_x_px_ = 0.0;
        pending_.reset();
        found = box;
      }
    }
  } else {
    pending_.reset();
    confirmations_ = 0;
  }

  pass_.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  // Keep the next passes within the budget: narrower strips when too slow,
  // wider again when there is room.
  const double budget = params_.detector.budget_ms;
  if (pass_.ms > budget && strip_width_px_ > 1.5 * h) {
    strip_width_px_ = std::max(1.5 * h, strip_width_px_ * 0.9 * budget / pass_.ms);
  } else if (pass_.ms < 0.5 * budget) {
    // Never wider than the frame: unbounded growth on fast passes overflowed
    // the int conversion in plan_strips (found by the guider's closed-loop test).
    strip_width_px_ = std::min(strip_width_px_ * 1.25, static_cast<double>(frame.cols));
  }
  return found;
}

}  // namespace followd::redetect
