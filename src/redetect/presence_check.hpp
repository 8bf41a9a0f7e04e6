// SPDX-License-Identifier: Apache-2.0
#pragma once
// Is the tracked box still on a person? The tracker's confidence cannot tell:
// a correlation filter that slid onto static background and learnt it there
// answers with a peak as high as on the target (0.93-0.97 for minutes in the
// simulator's long walk, robot at rest), and nothing jumps or leaves the
// image. So every `presence_period_s` the people detector looks at a region
// around the box (the box grown by `presence_margin` box heights, the person
// expected at the box's height, so small people are magnified); a detection
// covering the box (or covered by it) by `presence_overlap` of the smaller of
// the two is a hit. `presence_misses` checks in a row without a hit declare
// the target absent. The detector misses real people (pose, partial view,
// size), so a single miss says little; the run of misses spanning seconds is
// what is trusted, and a hit ends the run. The check is armed by its first
// hit on a target: a target the detector has never once found on its box (a
// head, a crouching surfer, a figure it cannot see at all such as the
// simulator's) gives no evidence that the detector could see it, so its
// misses decide nothing.
//
//   PresenceCheck presence(loss_params, detector);
//   presence.reset();                             // a new target
//   presence.restart();                           // the same target again (re-detected)
//   every tracked frame:
//     if (presence.update(frame, box, now_s).absent) -> lost, LossCause::kNoPerson
//
// Real-time: frames without a check cost nothing; a check is one detector
// pass on the region (the HOG pyramid allocates inside OpenCV).
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "core/geometry.hpp"
#include "redetect/detector.hpp"
#include "redetect/params.hpp"

namespace followd::redetect {

struct PresenceVerdict {
  bool checked = false;  ///< the detector ran on this frame
  bool person = false;   ///< it found a person on the box (only when checked)
  bool absent = false;   ///< armed, and `presence_misses` checks in a row found nobody
};

class PresenceCheck {
 public:
  PresenceCheck(const LossParams& params, Detector& detector);
  /// A new target: unarmed, the miss run forgotten, the first check one
  /// period after the next frame (the start box is trusted).
  void reset() noexcept;
  /// The same target again (re-detected): the miss run and the clock
  /// restart, the arming is kept (the detector has seen this person).
  void restart() noexcept;
  /// Every tracked frame, with the tracker's box on it and the frame's time.
  [[nodiscard]] PresenceVerdict update(const cv::Mat& frame, const core::Box& box, double now_s);

  [[nodiscard]] bool enabled() const noexcept { return params_.presence_period_s > 0.0; }
  /// The detector has found the person on the box at least once since reset().
  [[nodiscard]] bool armed() const noexcept { return armed_; }
  /// Checks in a row without a person (0 after a hit).
  [[nodiscard]] std::int64_t misses() const noexcept { return misses_; }
  /// Wall time of the last check in ms.
  [[nodiscard]] double last_check_ms() const noexcept { return last_ms_; }

  /// Where the detector looks for the person on `box`, clipped to `frame`.
  [[nodiscard]] cv::Rect region(const core::Box& box, cv::Size frame) const noexcept;
  /// Whether one of `people` is the person on `box`.
  [[nodiscard]] bool covers(const core::Box& box, const std::vector<Detection>& people) const noexcept;

 private:
  LossParams params_;
  Detector& detector_;
  std::vector<Detection> found_;
  bool started_ = false;  ///< a frame was seen since reset()/restart()
  bool armed_ = false;
  double next_check_s_ = 0.0;
  std::int64_t misses_ = 0;
  double last_ms_ = 0.0;
};

}  // namespace followd::redetect
