// SPDX-License-Identifier: Apache-2.0
#pragma once
// Decides, frame by frame, whether the tracker still holds the target
// (method.md 2.1): a weak response (peak or PSR) for a few frames in a row,
// the box leaving the image, or a sudden jump of scale or position.
// "Weak" is absolute (min_peak, min_psr) and relative to the running levels
// of peak and PSR learnt on this target: a filter that slid onto the
// background usually still answers with a peak well above any absolute
// floor, but clearly below what it gave on the target, and with a low PSR.
// Relative weakness needs both down: the PSR alone falls whenever something
// next to the target (a passer-by, clutter) raises the side-lobes while the
// peak stays on the target, which is no loss. A weak run is ended
// only by a frame that is back near the levels, so a drift that alternates
// weak and middling frames is still declared.
#include <cstdint>
#include <optional>

#include <opencv2/core.hpp>

#include "core/geometry.hpp"
#include "redetect/params.hpp"
#include "track/tracker.hpp"

namespace followd::redetect {

enum class LossCause : std::uint8_t {
  kNone,
  kWeakResponse,  ///< peak or PSR below threshold (or the tracker's per-frame lost flag) for `weak_frames`
                  ///< frames
  kLeftImage,     ///< less than `min_inside` of the box inside the image
  kScaleJump,     ///< box height changed by more than `max_scale_jump` in one frame
  kPositionJump,  ///< centre moved more than `max_jump_heights` box heights in one frame (or, with the
                  ///< heading, `max_scene_jump_heights` beyond the robot's rotation)
  kTrackerLost,   ///< the tracker returned no usable box (invalid or non-finite)
  kNoPerson,      ///< the people detector found nobody on the box for `presence_misses` checks
                  ///< (presence_check.hpp)
};

[[nodiscard]] const char* to_string(LossCause c) noexcept;

struct LossVerdict {
  bool lost = false;
  bool confident = false;  ///< strong enough to enter the target memory
  LossCause cause = LossCause::kNone;
};

/// Real-time safe (no allocation). Call reset() whenever tracking (re)starts.
class LossDetector {
 public:
  explicit LossDetector(const LossParams& params) : params_(params) {}
  void reset() noexcept;
  /// Tracking resumes on the same target (after re-detection): the run and
  /// the jump history restart, the learnt levels are kept.
  void restart() noexcept;
  /// The tracker's box was resized to `box` on purpose (scale re-anchor):
  /// the next frame is compared with it, not with the old size, and the
  /// levels are learnt again (the filter answers lower until it has re-learnt
  /// the person at the new size: in the simulator's square scenario the old
  /// levels declared 5 weak_response losses right after re-anchors).
  void rebase(const core::Box& box) noexcept;
  [[nodiscard]] double peak_level() const noexcept { return peak_level_; }
  [[nodiscard]] double psr_level() const noexcept { return psr_level_; }
  /// Judges one tracker result on a frame of `frame_size`. `heading_px`:
  /// the robot's heading as the horizontal image shift it causes (fx x
  /// heading in rad, CCW positive, any fixed origin; nullopt: no odometry):
  /// the box's motion less the heading's change since the last frame is the
  /// motion in the scene, which `max_scene_jump_heights` bounds.
  [[nodiscard]] LossVerdict update(const track::TrackResult& result, cv::Size frame_size,
                                   std::optional<double> heading_px = std::nullopt) noexcept;

 private:
  LossParams params_;
  std::int64_t weak_run_ = 0;
  std::int64_t frames_ = 0;  ///< since the last reset/restart
  std::int64_t level_updates_ = 0;
  double peak_level_ = 0.0;
  double psr_level_ = 0.0;
  core::Box previous_{};
  bool has_previous_ = false;
  std::optional<double> previous_heading_px_;  ///< the heading at previous_ (nullopt: unknown)
};

/// Fraction of the box area inside a frame of `frame_size`.
[[nodiscard]] double inside_fraction(const core::Box& box, cv::Size frame_size) noexcept;

}  // namespace followd::redetect
