// SPDX-License-Identifier: Apache-2.0
#pragma once
// A person's colour signature: the normalised RGB histogram (8 levels per
// channel) of the middle of the box (the central half of its width, 10-90 %
// of its height: the clothes, little background), compared by the
// Bhattacharyya coefficient. It does not care about pose or where in the box
// the colours are, which is what the correlation filter is sensitive to, so
// it separates a returning target (same clothes, new pose: the filter answers
// low) from a look-alike in other clothes (similar shape: the filter answers
// high). Fixed size, no allocation.
#include <array>

#include <opencv2/core.hpp>

#include "core/geometry.hpp"

namespace followd::redetect {

class ColourSignature {
 public:
  static constexpr int kLevels = 8;
  static constexpr int kBins = kLevels * kLevels * kLevels;

  /// Signature of `box` in `frame` (8-bit BGR; gray frames give an empty,
  /// invalid signature). Large boxes are sampled on a grid of at most ~4000 px.
  [[nodiscard]] static ColourSignature of(const cv::Mat& frame, const core::Box& box) noexcept;
  [[nodiscard]] bool valid() const noexcept { return valid_; }
  /// Bhattacharyya coefficient in [0, 1] (1: same distribution); 0 if either is invalid.
  [[nodiscard]] double similarity(const ColourSignature& other) const noexcept;

 private:
  std::array<float, kBins> density_{};
  bool valid_ = false;
};

}  // namespace followd::redetect
