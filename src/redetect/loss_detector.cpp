// SPDX-License-Identifier: Apache-2.0
#include "redetect/loss_detector.hpp"

#include <algorithm>
#include <cmath>

namespace followd::redetect {

const char* to_string(LossCause c) noexcept {
  switch (c) {
    case LossCause::kNone:
      return "none";
    case LossCause::kWeakResponse:
      return "weak_response";
    case LossCause::kLeftImage:
      return "left_image";
    case LossCause::kScaleJump:
      return "scale_jump";
    case LossCause::kPositionJump:
      return "position_jump";
    case LossCause::kTrackerLost:
      return "tracker_lost";
    case LossCause::kNoPerson:
      return "no_person";
  }
  return "unknown";
}

double inside_fraction(const core::Box& box, cv::Size frame_size) noexcept {
  if (!box.valid()) return 0.0;
  const core::Box image{0.0, 0.0, static_cast<double>(frame_size.width),
                        static_cast<double>(frame_size.height)};
  const double iw = std::min(box.right_px(), image.right_px()) - std::max(box.x_px, 0.0);
  const double ih = std::min(box.bottom_px(), image.bottom_px()) - std::max(box.y_px, 0.0);
  if (iw <= 0.0 || ih <= 0.0) return 0.0;
  return iw * ih / box.area_px2();
}

void LossDetector::reset() noexcept {
  restart();
  level_updates_ = 0;
  peak_level_ = psr_level_ = 0.0;
}

void LossDetector::restart() noexcept {
  weak_run_ = 0;
  frames_ = 0;
  has_previous_ = false;
}

void LossDetector::rebase(const core::Box& box) noexcept {
  reset();
  previous_ = box;
  has_previous_ = true;
  previous_heading_px_.reset();
}

LossVerdict LossDetector::update(const track::TrackResult& r, cv::Size frame_size,
                                 std::optional<double> heading_px) noexcept {
  LossVerdict v;
  const auto lose = [&](LossCause c) {
    v.lost = true;
    v.cause = c;
    has_previous_ = false;
    weak_run_ = 0;
    return v;
  };
  if (!r.box.valid() || !std::isfinite(r.peak) || !std::isfinite(r.psr)) return lose(LossCause::kTrackerLost);
  if (inside_fraction(r.box, frame_size) < params_.min_inside) return lose(LossCause::kLeftImage);
  if (has_previous_) {
    const double scale = r.box.h_px / previous_.h_px;
    if (std::abs(scale - 1.0) > params_.max_scale_jump) return lose(LossCause::kScaleJump);
    if (core::center_distance_px(r.box, previous_) > params_.max_jump_heights * previous_.h_px)
      return lose(LossCause::kPositionJump);
    // The image bound must let the robot's own rotation through (the scene
    // shifts sideways by it, the target with it). With the heading known, a
    // sideways jump in the image the rotation does not account for is lost
    // at a tighter bound: a tracker that jumped onto a neighbour while the
    // camera turned (the long-term eval's Bolt, seed 2: 45 px left against
    // the pan's 19 px right). The box must have jumped in the image too: one
    // that stays while the heading moves holds a target the robot turns
    // with (the eval's virtual camera follows its truth, also through the
    // OTB camera's own jerks: Couple f91, 43 px). Sideways only: the rotation
    // does not move the image vertically (the Surfer rides 0.5 heights a frame).
    if (params_.max_scene_jump_heights > 0.0 && heading_px && previous_heading_px_) {
      const double bound = params_.max_scene_jump_heights * previous_.h_px;
      const double image_dx = r.box.center().x_px - previous_.center().x_px;
      const double turn_px = *heading_px - *previous_heading_px_;
      if (std::abs(image_dx) > bound && std::abs(image_dx - turn_px) > bound)
        return lose(LossCause::kPositionJump);
    }
  }
  previous_ = r.box;
  has_previous_ = true;
  previous_heading_px_ = heading_px;
  // The tracker's own per-frame "lost" is at most one weak frame: a single
  // bad response (motion blur, a passing occluder) must not end the track.
  const bool learnt = level_updates_ > 0;
  // Relative weakness needs the peak AND the PSR down: a filter that slid
  // onto the background loses both, while a passer-by or clutter next to the
  // target raises the side-lobes (PSR falls) with the peak still on it.
  const bool relatively_weak =
      learnt && r.peak < params_.relative_weak * peak_level_ && r.psr < params_.relative_weak * psr_level_;
  const bool weak = (params_.count_tracker_flag && r.lost) || r.peak < params_.min_peak ||
                    r.psr < params_.min_psr || relatively_weak;
  const bool recovered = !weak && (!learnt || (r.peak >= params_.relative_recover * peak_level_ &&
                                               r.psr >= params_.relative_recover * psr_level_));
  if (weak) {
    ++weak_run_;
  } else if (recovered) {
    weak_run_ = 0;
  }
  if (weak_run_ >= params_.weak_frames) return lose(LossCause::kWeakResponse);
  // Levels: a running mean (cumulative first, then exponential) of frames
  // that are not weak, after the warm-up (the first frames of a fresh model
  // answer far above its steady level).
  if (++frames_ > params_.warmup_frames && !weak && weak_run_ == 0) {
    ++level_updates_;
    const double rate = std::max(params_.level_rate, 1.0 / static_cast<double>(level_updates_));
    peak_level_ += rate * (r.peak - peak_level_);
    psr_level_ += rate * (r.psr - psr_level_);
  }
  // A box touching the border is not confident either: part of the sample is
  // outside the image and would teach the memory the image edge.
  v.confident = r.peak >= params_.confident_peak && r.psr >= params_.confident_psr &&
                inside_fraction(r.box, frame_size) > 0.999;
  return v;
}

}  // namespace followd::redetect
