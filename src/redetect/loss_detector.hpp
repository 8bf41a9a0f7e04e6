// SPDX-License-Identifier: Apache-2.0
#pragma once
// Decides, frame by frame, whether the tracker still holds the target
// (method.md 2.1): a weak response (peak or PSR) for a few frames in a row,
// the box leaving the image, or a sudden jump of scale or position.
#include <cstdint>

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
  kPositionJump,  ///< centre moved more than `max_jump_heights` box heights in one frame
  kTrackerLost,   ///< the tracker returned no usable box (invalid or non-finite)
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
  /// Judges one tracker result on a frame of `frame_size`.
  [[nodiscard]] LossVerdict update(const track::TrackResult& result, cv::Size frame_size) noexcept;

 private:
  LossParams params_;
  std::int64_t weak_run_ = 0;
  core::Box previous_{};
  bool has_previous_ = false;
};

/// Fraction of the box area inside a frame of `frame_size`.
[[nodiscard]] double inside_fraction(const core::Box& box, cv::Size frame_size) noexcept;

}  // namespace followd::redetect
