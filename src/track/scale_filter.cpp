// SPDX-License-Identifier: Apache-2.0
#include "track/scale_filter.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace followd::track {
namespace {

constexpr int kCell = 4;

FeatureConfig fhog_only() {
  FeatureConfig f;
  f.cell_px = kCell;
  f.use_colour = false;
  f.use_histogram = false;
  return f;
}

}  // namespace

void ScaleFilter::init(const cv::Mat& bgr, core::Point2 center, cv::Size2d target_px,
                       const ScaleFilterConfig& cfg) {
  cfg_ = cfg;
  const int n = std::max(3, cfg.scales | 1);
  factors_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) factors_[static_cast<std::size_t>(i)] = std::pow(cfg.step, n / 2 - i);
  // Hann window without its zero end points; Gaussian label peaked at the
  // middle scale (no change).
  window_.create(1, n, CV_32F);
  cv::Mat label(1, n, CV_32F);
  const double sigma = std::sqrt(static_cast<double>(n)) * cfg.sigma_factor;
  for (int i = 0; i < n; ++i) {
    window_.at<float>(0, i) =
        static_cast<float>(0.5 - 0.5 * std::cos(2.0 * CV_PI * (i + 1) / static_cast<double>(n + 1)));
    const double d = i - n / 2;
    label.at<float>(0, i) = static_cast<float>(std::exp(-0.5 * d * d / (sigma * sigma)));
  }
  cv::dft(label, label_f_, cv::DFT_COMPLEX_OUTPUT);
  // Model patch: the target's aspect, area at most max_model_area, whole cells.
  const double f = std::min(1.0, std::sqrt(cfg.max_model_area / std::max(target_px.area(), 1.0)));
  model_px_ = {std::max(2, static_cast<int>(std::lround(target_px.width * f / kCell))) * kCell,
               std::max(2, static_cast<int>(std::lround(target_px.height * f / kCell))) * kCell};
  num_.release();
  den_.release();
  learn(bgr, center, target_px, 1.0);
}

// One fHOG column per scale, windowed along the scale axis, DFT along it.
void ScaleFilter::spectra(const cv::Mat& bgr, core::Point2 center, cv::Size2d target_px) {
  const cv::Size grid(model_px_.width / kCell, model_px_.height / kCell);
  const FeatureConfig cfg = fhog_only();
  const int d = grid.area() * cfg.channels();
  const int n = static_cast<int>(factors_.size());
  samples_.create(d, n, CV_32F);
  const cv::Size padded(model_px_.width + 2, model_px_.height + 2);
  const ColourHistogram none;
  for (int i = 0; i < n; ++i) {
    const double f = factors_[static_cast<std::size_t>(i)];
    // Source px per model px at this scale; the 1 px feature margin included.
    const double sx = target_px.width * f / model_px_.width;
    const double sy = target_px.height * f / model_px_.height;
    const cv::Size src(std::max(3, static_cast<int>(std::lround(padded.width * sx))),
                       std::max(3, static_cast<int>(std::lround(padded.height * sy))));
    cv::getRectSubPix(
        bgr, src, cv::Point2f(static_cast<float>(center.x_px - 0.5), static_cast<float>(center.y_px - 0.5)),
        crop_);
    cv::resize(crop_, patch_, padded, 0.0, 0.0, sx > 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
    extract_features(patch_, grid, cfg, none, feats_, fhog_);
    const float w = window_.at<float>(0, i);
    int row = 0;
    for (const auto& ch : feats_) {
      for (int r = 0; r < ch.rows; ++r) {
        const auto* src_row = ch.ptr<float>(r);
        for (int c = 0; c < ch.cols; ++c) samples_.at<float>(row++, i) = w * src_row[c];
      }
    }
  }
  cv::dft(samples_, samples_f_, cv::DFT_ROWS | cv::DFT_COMPLEX_OUTPUT);
}

void ScaleFilter::learn(const cv::Mat& bgr, core::Point2 center, cv::Size2d target_px, double rate) {
  if (factors_.empty() || rate <= 0.0) return;
  spectra(bgr, center, target_px);
  const int d = samples_f_.rows;
  const int n = samples_f_.cols;
  cv::Mat num(d, n, CV_32FC2);
  cv::Mat den = cv::Mat::zeros(1, n, CV_32F);
  const auto* y = label_f_.ptr<cv::Vec2f>(0);
  auto* dn = den.ptr<float>(0);
  for (int r = 0; r < d; ++r) {
    const auto* x = samples_f_.ptr<cv::Vec2f>(r);
    auto* o = num.ptr<cv::Vec2f>(r);
    for (int c = 0; c < n; ++c) {
      // y^ . conj(x^)
      o[c] = {y[c][0] * x[c][0] + y[c][1] * x[c][1], y[c][1] * x[c][0] - y[c][0] * x[c][1]};
      dn[c] += x[c][0] * x[c][0] + x[c][1] * x[c][1];
    }
  }
  if (rate >= 1.0 || num_.empty()) {
    num_ = num;
    den_ = den;
  } else {
    cv::addWeighted(num_, 1.0 - rate, num, rate, 0.0, num_);
    cv::addWeighted(den_, 1.0 - rate, den, rate, 0.0, den_);
  }
}

double ScaleFilter::estimate(const cv::Mat& bgr, core::Point2 center, cv::Size2d target_px) {
  if (!valid()) return 1.0;
  spectra(bgr, center, target_px);
  const int d = samples_f_.rows;
  const int n = samples_f_.cols;
  cv::Mat sum = cv::Mat::zeros(1, n, CV_32FC2);
  auto* s = sum.ptr<cv::Vec2f>(0);
  for (int r = 0; r < d; ++r) {
    const auto* a = num_.ptr<cv::Vec2f>(r);
    const auto* z = samples_f_.ptr<cv::Vec2f>(r);
    for (int c = 0; c < n; ++c) {
      s[c][0] += a[c][0] * z[c][0] - a[c][1] * z[c][1];
      s[c][1] += a[c][0] * z[c][1] + a[c][1] * z[c][0];
    }
  }
  const auto l = static_cast<float>(cfg_.lambda);
  const auto* dn = den_.ptr<float>(0);
  for (int c = 0; c < n; ++c) s[c] *= 1.0F / (dn[c] + l);
  cv::dft(sum, response_, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  cv::Point best;
  cv::minMaxLoc(response_, nullptr, nullptr, nullptr, &best);
  const int i = best.x;
  double index = i;
  // Parabola vertex through the peak and its neighbours (eq. 22).
  if (i > 0 && i + 1 < n) {
    const double ym = response_.at<float>(0, i - 1);
    const double y0 = response_.at<float>(0, i);
    const double yp = response_.at<float>(0, i + 1);
    const double curv = ym - 2.0 * y0 + yp;
    if (curv < 0.0) index += std::clamp(0.5 * (ym - yp) / curv, -0.5, 0.5);
  }
  // factors_ are step^(n/2 - i): interpolate in the exponent.
  const double factor = std::pow(cfg_.step, static_cast<double>(n / 2) - index);
  // Guard (1.4): a fit beyond +-guard falls back to the best sampled scale,
  // itself limited to the guard.
  if (std::abs(factor - 1.0) > cfg_.guard) {
    return std::clamp(factors_[static_cast<std::size_t>(i)], 1.0 / (1.0 + cfg_.guard), 1.0 + cfg_.guard);
  }
  return factor;
}

}  // namespace followd::track
