// SPDX-License-Identifier: Apache-2.0
#include "track/scale_filter.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "track/sample.hpp"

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
  // One crop covering the largest scale, area-averaged once to the model
  // resolution of the middle scale (`master_`); every scale's sample is then
  // a small bilinear warp of it (the per-scale ratio stays within step^(S/2),
  // so no further anti-aliasing is needed).
  const double s0x = target_px.width / model_px_.width;  // source px per model px at factor 1
  const double s0y = target_px.height / model_px_.height;
  const double fmax = factors_.front();
  const double cx = center.x_px - 0.5;  // pixel-centre coordinates
  const double cy = center.y_px - 0.5;
  const double hw = 0.5 * padded.width * s0x * fmax + 2.0;
  const double hh = 0.5 * padded.height * s0y * fmax + 2.0;
  const cv::Rect region(static_cast<int>(std::floor(cx - hw)), static_cast<int>(std::floor(cy - hh)),
                        static_cast<int>(std::ceil(2.0 * hw)) + 1, static_cast<int>(std::ceil(2.0 * hh)) + 1);
  const cv::Mat crop = crop_region(bgr, region, crop_);
  // Master px per source px (never above 1: small targets are not upsampled here).
  const double mx = std::min(1.0, 1.0 / s0x);
  const double my = std::min(1.0, 1.0 / s0y);
  cv::Mat master = crop;  // a view: never written to
  if (mx < 1.0 || my < 1.0) {
    const cv::Size master_size(std::max(1, static_cast<int>(std::lround(region.width * mx))),
                               std::max(1, static_cast<int>(std::lround(region.height * my))));
    cv::resize(crop, master_, master_size, 0.0, 0.0, cv::INTER_AREA);
    master = master_;
  }
  const double ax = static_cast<double>(master.cols) / region.width;  // exact resize ratios
  const double ay = static_cast<double>(master.rows) / region.height;
  for (int i = 0; i < n; ++i) {
    const double f = factors_[static_cast<std::size_t>(i)];
    // Output px (u, v) of the padded sample -> source px -> master px.
    const double sx = s0x * f * ax;
    const double sy = s0y * f * ay;
    const double ox = ax * (cx - region.x + 0.5) - 0.5 - sx * 0.5 * (padded.width - 1);
    const double oy = ay * (cy - region.y + 0.5) - 0.5 - sy * 0.5 * (padded.height - 1);
    const cv::Matx23d m(sx, 0.0, ox, 0.0, sy, oy);
    cv::warpAffine(master, patch_, m, padded, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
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
