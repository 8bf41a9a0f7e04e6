// SPDX-License-Identifier: Apache-2.0
#pragma once
// The separate scale filter of method.md 1.4 (paper eq. 22): a 1-D
// correlation filter over S scales of the target (DSST-style, written here).
// Each scale's sample is the target box times a scale factor, described by
// fHOG on a grid of model_px / 4 cells, the cells read from one orientation
// integral of the frame (features.hpp); the response over the scale
// axis is refined by the parabola through its peak and neighbours, and the
// +-guard limits the change per frame.
//
// The DFT along the scale axis is done here on the S x d sample matrix as S
// weighted sums of contiguous feature vectors, keeping only the S/2 + 1
// non-redundant frequencies of the real samples: cv::dft with DFT_ROWS on a
// d x 11 matrix (d ~ 6000 for a 4096 px^2 sample) cost 1.2 ms per call,
// more than the rest of the tracker (measured, tools/eval/bench_track.cpp).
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
  /// A sample's factor f stretches its width by f^width_share, its height by f
  /// (TrackerParams::scale_width_share; 1: the box as a whole).
  double width_share = 1.0;
};

class ScaleFilter {
 public:
  /// (Re)starts on the target `target_px` at `center` of `bgr`.
  void init(const cv::Mat& bgr, core::Point2 center, cv::Size2d target_px, const ScaleFilterConfig& cfg);
  [[nodiscard]] bool valid() const noexcept { return !num_re_.empty(); }
  /// Takes the frame's samples around `center` for estimate() and learn():
  /// sizes up to the guard beyond `target_px` are covered.
  void observe(const cv::Mat& bgr, core::Point2 center, cv::Size2d target_px);
  /// Relative scale of the target in the observed frame, against `target_px`.
  [[nodiscard]] double estimate(cv::Size2d target_px);
  /// Blends the observed frame's samples at `target_px` into the filter with `rate` (1 = replace).
  void learn(cv::Size2d target_px, double rate);

 private:
  /// Samples of the S scales -> their spectra (spec_re_, spec_im_).
  void spectra(cv::Size2d target_px);
  [[nodiscard]] int frequencies() const noexcept { return static_cast<int>(factors_.size()) / 2 + 1; }

  ScaleFilterConfig cfg_{};
  std::vector<double> factors_;
  std::vector<float> window_;               // S: Hann window along the scale axis
  std::vector<float> cos_, sin_;            // K x S: DFT tables, K = S/2 + 1 frequencies
  std::vector<float> label_re_, label_im_;  // K: label spectrum
  cv::Size model_px_{};
  // The filter, frequency-major: row k holds frequency k of every feature.
  cv::Mat num_re_, num_im_;  // K x d CV_32F
  std::vector<float> den_;   // K: summed sample energy per frequency
  // scratch
  cv::Mat crop_, master_;
  OrientationIntegral orientations_;  // of the observed frame's crop
  cv::Size2d master_per_px_{};        // its px per image px
  cv::Point2d center_in_master_{};    // the observed centre in its edge coordinates
  cv::Mat samples_;                   // S x d CV_32F: windowed features of scale i in row i
  cv::Mat spec_re_, spec_im_;         // K x d CV_32F: their spectra
  std::vector<float> response_;       // S
  std::vector<cv::Mat> feats_;
  FhogScratch fhog_;
};

}  // namespace followd::track
