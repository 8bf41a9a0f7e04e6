// SPDX-License-Identifier: Apache-2.0
#pragma once
// Resampling a window of the frame into a small patch (the KCF sample and
// the scale filter's samples). Outside the image the border pixels are
// replicated.
#include <opencv2/core.hpp>

#include "core/geometry.hpp"

namespace followd::track {

struct SampleScratch {
  cv::Mat border;  ///< the region with replicated border, when it leaves the image
  cv::Mat master;  ///< the region area-averaged to about the patch resolution
};

/// `region` of `bgr`: a view when it lies inside the image, else a copy in
/// `border` with the pixels beyond the image replicated.
[[nodiscard]] cv::Mat crop_region(const cv::Mat& bgr, const cv::Rect& region, cv::Mat& border);

/// The window of `window_px` centred at `center` (image px, pixel edges at
/// integers) resampled to `patch_size` (8-bit BGR). Down-sampling by more
/// than 1.5 area-averages the integer region once and shifts it to the
/// sub-pixel centre by a small bilinear warp (no full-resolution copy);
/// otherwise one bilinear warp.
void sample_window(const cv::Mat& bgr, core::Point2 center, cv::Size2d window_px, cv::Size patch_size,
                   SampleScratch& s, cv::Mat& patch);

}  // namespace followd::track
