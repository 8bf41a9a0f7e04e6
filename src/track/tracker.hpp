// SPDX-License-Identifier: Apache-2.0
#pragma once
// The tracker contract used by the guider, the re-detector and followd-eval.
// "Lost" is a result, not an error: update() always returns a box with its
// confidence and never throws on a bad frame.
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "core/geometry.hpp"

namespace followd::track {

struct TrackResult {
  core::Box box{};    ///< best estimate (last good box when lost)
  double peak = 0.0;  ///< correlation peak value (method.md 1.1)
  double psr = 0.0;   ///< peak-to-sidelobe ratio
  bool lost = false;  ///< the tracker itself considers the target lost
};

class Tracker {
 public:
  virtual ~Tracker() = default;
  /// Starts (or restarts, at any time) tracking `box` in `frame` (BGR or gray).
  /// Returns false, and keeps no target, when the box is unusable.
  virtual bool init(const cv::Mat& frame, const core::Box& box) = 0;
  /// Tracks into the next frame. Never throws; a bad frame returns lost.
  virtual TrackResult update(const cv::Mat& frame) = 0;
  /// The camera's own motion since the last frame moved the scene by
  /// `scene_shift_px` in the image (a robot turning left, CCW, moves it right,
  /// + x): the guider's heading change, followd-eval's pan. Called before the
  /// update() of the frame it moved into; calls add up until then. Trackers
  /// that cannot use it ignore it.
  virtual void camera_moved(core::Point2 /*scene_shift_px*/) {}
  /// Continues tracking with the box resized to `box` (same target, model
  /// kept; e.g. the people detector measured its size), from `frame`.
  /// Returns false, changing nothing, when unsupported or unusable.
  virtual bool rescale(const cv::Mat& /*frame*/, const core::Box& /*box*/) { return false; }
  [[nodiscard]] virtual std::string name() const = 0;
  /// The screening mask the tracker weights its sample with (method.md 1.2,
  /// TCB), on its feature grid over the sample window (centred on the box,
  /// `padding` times its size), CV_32F in [0, 1]; an empty Mat when the
  /// tracker has none. A copy: safe to keep. For display (replay --video).
  [[nodiscard]] virtual cv::Mat mask() const { return {}; }
};

}  // namespace followd::track
