// SPDX-License-Identifier: Apache-2.0
#pragma once
// The separate scale filter of method.md 1.4 (paper eq. 22): a 1-D
// correlation filter over S scales of the target (DSST-style, written here).
// Each scale's sample is the target box times a scale factor, resampled to
// one small model size and described by fHOG; the response over the scale
// axis is refined by the parabola through its peak and neighbours, and the
// +-guard limits the change per frame.
#include <vector>

#include <opencv2/core.hpp>

#include "core/geometry.hpp"
#include "track/features.hpp"

namespace followd::track {

struct ScaleFilterConfig {
  int scales = 11;                 ///< S, odd
  double step = 1.04;              ///< ratio between neighbouring scales
  double sigma_factor = 0.25;      ///< label sigma over sqrt(S)
  double lambda = 1e-2;            ///< regulariser
  double max_model_area = 4096.0;  ///< model patch area cap, px (TrackerParams::scale_model_area)
  double guard = 0.2;              ///< larger relative changes fall back to the best sample
};

class ScaleFilter {
 public:
  /// (Re)starts on the target `target_px` at `center` of `bgr`.
  void init(const cv::Mat& bgr, core::Point2 center, cv::Size2d target_px, const ScaleFilterConfig& cfg);
  [[nodiscard]] bool valid() const noexcept { return !den_.empty(); }
  /// Relative scale of the target at `center` now, against `target_px`.
  [[nodiscard]] double estimate(const cv::Mat& bgr, core::Point2 center, cv::Size2d target_px);
  /// Blends the samples at `target_px` into the filter with `rate` (1 = replace).
  void learn(const cv::Mat& bgr, core::Point2 center, cv::Size2d target_px, double rate);

 private:
  void spectra(const cv::Mat& bgr, core::Point2 center, cv::Size2d target_px);

  ScaleFilterConfig cfg_{};
  std::vector<double> factors_;
  cv::Mat window_;   // 1 x S
  cv::Mat label_f_;  // 1 x S CV_32FC2
  cv::Size model_px_{};
  cv::Mat num_;  // d x S CV_32FC2
  cv::Mat den_;  // 1 x S CV_32F
  // scratch
  cv::Mat crop_, master_, patch_, samples_, samples_f_, product_, response_;
  std::vector<cv::Mat> feats_;
  FhogScratch fhog_;
};

}  // namespace followd::track
