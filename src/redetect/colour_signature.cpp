// SPDX-License-Identifier: Apache-2.0
#include "redetect/colour_signature.hpp"

#include <algorithm>
#include <cmath>

namespace followd::redetect {

ColourSignature ColourSignature::of(const cv::Mat& frame, const core::Box& box) noexcept {
  ColourSignature s;
  if (frame.empty() || frame.type() != CV_8UC3 || !box.valid()) return s;
  const double x0 = std::max(box.x_px + 0.25 * box.w_px, 0.0);
  const double x1 = std::min(box.x_px + 0.75 * box.w_px, static_cast<double>(frame.cols));
  const double y0 = std::max(box.y_px + 0.10 * box.h_px, 0.0);
  const double y1 = std::min(box.y_px + 0.90 * box.h_px, static_cast<double>(frame.rows));
  if (x1 - x0 < 2.0 || y1 - y0 < 2.0) return s;
  const int c0 = static_cast<int>(x0);
  const int c1 = static_cast<int>(x1);
  const int r0 = static_cast<int>(y0);
  const int r1 = static_cast<int>(y1);
  // A sample grid of about 4000 pixels bounds the time for any box size.
  const double area = static_cast<double>(c1 - c0) * (r1 - r0);
  const int step = std::max(1, static_cast<int>(std::sqrt(area / 4000.0)));
  constexpr int kShift = 5;  // 256 / kLevels = 32 = 2^5
  float total = 0.0F;
  for (int r = r0; r < r1; r += step) {
    const auto* px = frame.ptr<cv::Vec3b>(r);
    for (int c = c0; c < c1; c += step) {
      const cv::Vec3b& p = px[c];
      s.density_[static_cast<std::size_t>(((p[0] >> kShift) * kLevels + (p[1] >> kShift)) * kLevels +
                                          (p[2] >> kShift))] += 1.0F;
      total += 1.0F;
    }
  }
  if (total <= 0.0F) return s;
  for (auto& d : s.density_) d /= total;
  s.valid_ = true;
  return s;
}

double ColourSignature::similarity(const ColourSignature& other) const noexcept {
  if (!valid_ || !other.valid_) return 0.0;
  double bc = 0.0;
  for (std::size_t i = 0; i < density_.size(); ++i) {
    bc += std::sqrt(static_cast<double>(density_[i]) * static_cast<double>(other.density_[i]));
  }
  return std::min(bc, 1.0);
}

}  // namespace followd::redetect
