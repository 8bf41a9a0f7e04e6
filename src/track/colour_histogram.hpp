// SPDX-License-Identifier: Apache-2.0
#pragma once
// Foreground/background colour histograms and the per-pixel target
// likelihood P(target | colour) they give (the colour model of DAT/Staple,
// written here). Used as one more feature channel of the KCF sample: unlike
// gradients, it separates a person's clothes from a moving, strongly
// textured background (method.md 1.1, "colour channel set").
#include <opencv2/core.hpp>

namespace followd::track {

class ColourHistogram {
 public:
  static constexpr int kBinsPerChannel = 16;  ///< 16^3 RGB bins of 16 levels
  static constexpr int kBins = kBinsPerChannel * kBinsPerChannel * kBinsPerChannel;

  [[nodiscard]] bool valid() const noexcept { return !likelihood_.empty(); }
  void reset() { fg_.release(), bg_.release(), likelihood_.release(); }
  [[nodiscard]] ColourHistogram clone() const;

  /// Blends the colour densities of `bgr` (8-bit) weighted by `fg_weight` /
  /// `bg_weight` (CV_32F, same size) into the model with `rate` (1 = replace).
  void learn(const cv::Mat& bgr, const cv::Mat& fg_weight, const cv::Mat& bg_weight, double rate);

  /// Mean of P(target | colour) - 0.5 over each `cell` x `cell` block of
  /// `bgr`, times `weight`, into `out` (grid size, CV_32F). Colours never
  /// seen score 0 (neutral).
  void cell_likelihood(const cv::Mat& bgr, cv::Size grid, int cell, float weight, cv::Mat& out) const;

  /// P(target | colour) of one pixel; 0.5 when the model is empty.
  [[nodiscard]] float likelihood(const cv::Vec3b& px) const;

  /// Histogram bin of a BGR pixel.
  [[nodiscard]] static int bin(const cv::Vec3b& px) noexcept {
    return ((px[0] >> 4) * kBinsPerChannel + (px[1] >> 4)) * kBinsPerChannel + (px[2] >> 4);
  }

 private:
  cv::Mat fg_;          // 1 x kBins CV_32F, density (sums to 1)
  cv::Mat bg_;          // 1 x kBins CV_32F, density
  cv::Mat likelihood_;  // 1 x kBins CV_32F, fg / (fg + bg)
};

}  // namespace followd::track
