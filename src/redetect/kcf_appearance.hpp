// SPDX-License-Identifier: Apache-2.0
#pragma once
// The target memory over followd's own tracker: snapshots are
// track::FilterModel copies (alpha_hat, x_hat, window, mask, target size),
// probes and the hand-back use KcfTracker::probe / resume.
#include <array>

#include "redetect/appearance.hpp"
#include "track/kcf_tracker.hpp"

namespace followd::redetect {

class KcfAppearance final : public Appearance {
 public:
  explicit KcfAppearance(track::KcfTracker& tracker) : tracker_(tracker) {}
  /// Deep copy of the tracker's model (allocates: once per `snapshot_every`
  /// confident frames, not per frame).
  void store(std::size_t slot, const cv::Mat& frame, const core::Box& box) override;
  void freeze(std::size_t slot) override;
  [[nodiscard]] Probe probe(const cv::Mat& frame, core::Point2 center, double target_h_px) const override;
  [[nodiscard]] Probe probe_snapshot(std::size_t slot, const cv::Mat& frame, core::Point2 center,
                                     double target_h_px) const override;
  bool resume(const cv::Mat& frame, const core::Box& box) override;
  /// The filter retrained on `box` (KcfTracker::rescale: the colour model
  /// keeps its history).
  bool relearn(const cv::Mat& frame, const core::Box& box) override;
  /// Cells of the frozen model's feature grid (what one probe evaluates;
  /// 0 before a freeze). For FixedCostModel.
  [[nodiscard]] int frozen_grid_cells() const noexcept { return slots_[frozen_].grid.area(); }

 private:
  track::KcfTracker& tracker_;
  std::array<track::FilterModel, kSlots + 1> slots_{};  ///< the ring, then the reference
  std::size_t frozen_ = 0;
};

}  // namespace followd::redetect
