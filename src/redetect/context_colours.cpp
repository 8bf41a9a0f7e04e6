// SPDX-License-Identifier: Apache-2.0
#include "redetect/context_colours.hpp"

#include <algorithm>
#include <cmath>

namespace followd::redetect {

void ContextColours::clear() noexcept { count_ = 0; }

void ContextColours::keep(const ColourSignature& s, double likeness) noexcept {
  if (count_ < kCapacity) {
    kept_[count_++] = {s, likeness};
    return;
  }
  auto least = std::min_element(kept_.begin(), kept_.end(),
                                [](const Negative& a, const Negative& b) { return a.likeness < b.likeness; });
  if (likeness > least->likeness) *least = {s, likeness};
}

void ContextColours::observe(const cv::Mat& frame, const core::Box& target,
                             const ColourSignature& target_colour) noexcept {
  if (!target.valid() || !target_colour.valid() || frame.empty()) return;
  const double w = target.w_px;
  const double h = target.h_px;
  const double step_y = 0.5 * h;
  // The grid is anchored on the target so that it never straddles it.
  const double x0 = target.x_px - std::floor(target.x_px / w) * w;
  const double y0 = target.y_px - std::floor(target.y_px / step_y) * step_y;
  for (double y = y0; y + h <= frame.rows + 0.5 * h; y += step_y) {
    for (double x = x0; x + w <= frame.cols + 0.5 * w; x += w) {
      // Not on the target (it overlaps by less than half a box either way).
      if (std::abs(x - target.x_px) < w && std::abs(y - target.y_px) < h) continue;
      const auto s = ColourSignature::of(frame, {x, y, w, h});
      if (s.valid()) keep(s, s.similarity(target_colour));
    }
  }
}

double ContextColours::closest(const ColourSignature& c) const noexcept {
  double best = 0.0;
  for (std::size_t i = 0; i < count_; ++i) best = std::max(best, c.similarity(kept_[i].colour));
  return best;
}

double ContextColours::weakest_kept() const noexcept {
  if (count_ == 0) return 0.0;
  double least = kept_[0].likeness;
  for (std::size_t i = 1; i < count_; ++i) least = std::min(least, kept_[i].likeness);
  return least;
}

}  // namespace followd::redetect
