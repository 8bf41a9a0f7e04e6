// SPDX-License-Identifier: Apache-2.0
#pragma once
// The re-detector the guider calls once per frame (method.md 2, paper IV).
//
//   Redetector rd(params, detector, appearance);
//   rd.start(frame, box);                       // a new target, tracker initialised on it
//   loop:
//     if (!rd.lost()) {
//       auto r = tracker.update(frame);
//       auto v = rd.on_tracking(frame, r);      // loss decision + memory
//       if (v.lost) -> Measurement{kLost, search_side()}, servo turns that way
//     } else {
//       auto box = rd.search(frame, seconds_lost, ego_px);
//       if (box) -> tracker was resumed on *box with the memorised model
//       else if (seconds_lost > guider.search_timeout_s) -> stop, target gone
//     }
//
// search() runs one time-bounded detection pass per call: the rule-1 gate
// (a disc around the last centre shifted by the ego-motion, widening with
// the time lost and the ego-motion) is cut into strips, loss side first,
// each strip small enough for `detector.budget_ms`; every candidate in the
// strip plus the predicted centre itself is probed against the frozen memory;
// the best response (rule 2) must lie in the gate (rule 1) and reach
// `accept_threshold` (rule 3); it is re-located (eq. 26-27) and must be found
// again in `confirm_passes` consecutive frames before tracking is resumed.
// Otherwise nothing is adopted: the target is unique.
//
// Not thread safe; runs in the vision worker. Allocation: the HOG pyramid.
#include <chrono>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "core/geometry.hpp"
#include "core/message.hpp"
#include "redetect/appearance.hpp"
#include "redetect/detector.hpp"
#include "redetect/loss_detector.hpp"
#include "redetect/params.hpp"
#include "redetect/target_memory.hpp"
#include "track/tracker.hpp"

namespace followd::redetect {

/// What one search() call did, for metrics and logs.
struct PassReport {
  double ms = 0.0;            ///< wall time of the pass
  int candidates = 0;         ///< detector boxes plus predicted centres probed
  double best_peak = 0.0;     ///< highest memory response among them (rule 2)
  bool best_in_gate = false;  ///< rule 1 held for the best
  bool accepted = false;      ///< all rules held (possibly awaiting confirmation)
  cv::Rect strip;             ///< the detection region of this pass
};

class Redetector {
 public:
  Redetector(const RedetectParams& params, Detector& detector, Appearance& appearance);

  /// A new target: forgets the memory and starts tracking state.
  void start(const cv::Mat& frame, const core::Box& box);
  /// Call on every frame the tracker ran, with its result. Decides the loss,
  /// feeds the memory with confident frames; on loss freezes the memory.
  LossVerdict on_tracking(const cv::Mat& frame, const track::TrackResult& result);
  /// Declares the target lost now (e.g. the guider's own decision).
  void declare_lost(cv::Size frame_size);
  /// One detection pass while lost. `seconds_lost` since the loss; `ego_px`:
  /// horizontal image shift of the scene caused by the robot's own rotation
  /// since the loss (positive: scene moved right, i.e. robot turned left),
  /// 0 when unknown. Returns the re-located box after the tracker was resumed
  /// on it with the memorised model; nullopt: keep searching.
  std::optional<core::Box> search(const cv::Mat& frame, double seconds_lost, double ego_px = 0.0);

  [[nodiscard]] bool lost() const noexcept { return lost_; }
  /// Side where the target was last seen going (for the active search).
  [[nodiscard]] core::Side search_side() const noexcept { return side_; }
  /// Last confident box before the loss.
  [[nodiscard]] const core::Box& last_box() const noexcept { return last_box_; }
  [[nodiscard]] const PassReport& last_pass() const noexcept { return pass_; }
  [[nodiscard]] const TargetMemory& memory() const noexcept { return memory_; }

  /// Rule 1 gate radius (eq. 23) in px for a target `h_px` tall.
  [[nodiscard]] double gate_radius_px(double h_px, double seconds_lost, double ego_px) const noexcept;

 private:
  struct Scored {
    core::Point2 center;
    double peak = 0.0;
  };
  void on_loss(cv::Size frame_size);
  void plan_strips(cv::Size frame, core::Point2 gate_center, double radius, double h_px);
  [[nodiscard]] Scored relocate(const cv::Mat& frame, core::Point2 center, double h_px) const;

  RedetectParams params_;
  Detector& detector_;
  Appearance& appearance_;
  LossDetector loss_;
  TargetMemory memory_;

  bool lost_ = false;
  core::Side side_ = core::Side::kUnknown;
  core::Box last_box_{};          ///< last box of a non-lost frame
  core::Box memory_box_{};        ///< target size at the frozen snapshot
  double velocity_x_px_ = 0.0;    ///< smoothed horizontal image velocity, px/frame
  std::vector<cv::Rect> strips_;  ///< detection regions still to scan this round
  std::size_t next_strip_ = 0;
  double strip_width_px_ = 0.0;          ///< adapted to keep a pass within the budget
  std::optional<core::Point2> pending_;  ///< accepted, awaiting confirmation
  int confirmations_ = 0;
  std::vector<Detection> detections_;
  PassReport pass_;
};

}  // namespace followd::redetect
