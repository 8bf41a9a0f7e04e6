// SPDX-License-Identifier: Apache-2.0
#include "track/colour_histogram.hpp"

#include <algorithm>

namespace followd::track {
namespace {

// Weighted histogram of `bgr`, normalised to a density; all zero when the
// weights are.
void density(const cv::Mat& bgr, const cv::Mat& weight, cv::Mat& out) {
  out = cv::Mat::zeros(1, ColourHistogram::kBins, CV_32F);
  auto* h = out.ptr<float>(0);
  double total = 0.0;
  for (int r = 0; r < bgr.rows; ++r) {
    const auto* px = bgr.ptr<cv::Vec3b>(r);
    const auto* w = weight.ptr<float>(r);
    for (int c = 0; c < bgr.cols; ++c) {
      if (w[c] <= 0.0F) continue;
      h[ColourHistogram::bin(px[c])] += w[c];
      total += w[c];
    }
  }
  if (total > 0.0) out /= total;
}

}  // namespace

ColourHistogram ColourHistogram::clone() const {
  ColourHistogram h;
  h.fg_ = fg_.clone();
  h.bg_ = bg_.clone();
  h.likelihood_ = likelihood_.clone();
  return h;
}

void ColourHistogram::learn(const cv::Mat& bgr, const cv::Mat& fg_weight, const cv::Mat& bg_weight,
                            double rate) {
  cv::Mat fg;
  cv::Mat bg;
  density(bgr, fg_weight, fg);
  density(bgr, bg_weight, bg);
  if (rate >= 1.0 || !valid()) {
    fg_ = fg;
    bg_ = bg;
  } else {
    cv::addWeighted(fg_, 1.0 - rate, fg, rate, 0.0, fg_);
    cv::addWeighted(bg_, 1.0 - rate, bg, rate, 0.0, bg_);
  }
  likelihood_.create(1, kBins, CV_32F);
  const auto* f = fg_.ptr<float>(0);
  const auto* b = bg_.ptr<float>(0);
  auto* l = likelihood_.ptr<float>(0);
  // Colours seen in neither region stay neutral (0.5); the small prior keeps
  // a colour seen a few times in one region only from scoring exactly 0 or 1.
  constexpr float kPrior = 1e-5F;
  for (int i = 0; i < kBins; ++i) l[i] = (f[i] + kPrior) / (f[i] + b[i] + 2.0F * kPrior);
}

float ColourHistogram::likelihood(const cv::Vec3b& px) const {
  return valid() ? likelihood_.at<float>(0, bin(px)) : 0.5F;
}

void ColourHistogram::cell_likelihood(const cv::Mat& bgr, cv::Size grid, int cell, float weight,
                                      cv::Mat& out) const {
  out.create(grid, CV_32F);
  if (!valid()) {
    out.setTo(0.0F);
    return;
  }
  const auto* l = likelihood_.ptr<float>(0);
  const float scale = weight / static_cast<float>(cell * cell);
  for (int gr = 0; gr < grid.height; ++gr) {
    auto* dst = out.ptr<float>(gr);
    std::fill(dst, dst + grid.width, 0.0F);
    for (int y = gr * cell; y < (gr + 1) * cell; ++y) {
      const auto* px = bgr.ptr<cv::Vec3b>(y);
      for (int gc = 0; gc < grid.width; ++gc) {
        float s = 0.0F;
        for (int x = gc * cell; x < (gc + 1) * cell; ++x) s += l[bin(px[x])] - 0.5F;
        dst[gc] += s;
      }
    }
    for (int gc = 0; gc < grid.width; ++gc) dst[gc] *= scale;
  }
}

}  // namespace followd::track
