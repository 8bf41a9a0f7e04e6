// SPDX-License-Identifier: Apache-2.0
#include "track/scale_filter.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "track/sample.hpp"

namespace followd::track {
namespace {

constexpr int kCell = 4;

}  // namespace

void ScaleFilter::init(const cv::Mat& bgr, core::Point2 center, cv::Size2d target_px,
                       const ScaleFilterConfig& cfg) {
  cfg_ = cfg;
  const int n = std::max(3, cfg.scales | 1);
  const auto un = static_cast<std::size_t>(n);
  factors_.resize(un);
  for (int i = 0; i < n; ++i) factors_[static_cast<std::size_t>(i)] = std::pow(cfg.step, n / 2 - i);
  // Hann window without its zero end points; Gaussian label peaked at the
  // middle scale (no change).
  window_.resize(un);
  cv::Mat label(1, n, CV_32F);
  const double sigma = std::sqrt(static_cast<double>(n)) * cfg.sigma_factor;
  for (int i = 0; i < n; ++i) {
    window_[static_cast<std::size_t>(i)] =
        static_cast<float>(0.5 - 0.5 * std::cos(2.0 * CV_PI * (i + 1) / static_cast<double>(n + 1)));
    const double d = i - n / 2;
    label.at<float>(0, i) = static_cast<float>(std::exp(-0.5 * d * d / (sigma * sigma)));
  }
  // DFT tables of the K non-redundant frequencies: X_k = sum_i x_i e^(-2 pi i k j / S).
  const int k_count = frequencies();
  const auto uk = static_cast<std::size_t>(k_count);
  cos_.resize(uk * un);
  sin_.resize(uk * un);
  for (int k = 0; k < k_count; ++k) {
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * CV_PI * static_cast<double>(k * i % n) / n;
      cos_[static_cast<std::size_t>(k * n + i)] = static_cast<float>(std::cos(a));
      sin_[static_cast<std::size_t>(k * n + i)] = static_cast<float>(std::sin(a));
    }
  }
  cv::Mat label_f;
  cv::dft(label, label_f, cv::DFT_COMPLEX_OUTPUT);
  label_re_.resize(uk);
  label_im_.resize(uk);
  for (int k = 0; k < k_count; ++k) {
    label_re_[static_cast<std::size_t>(k)] = label_f.at<cv::Vec2f>(0, k)[0];
    label_im_[static_cast<std::size_t>(k)] = label_f.at<cv::Vec2f>(0, k)[1];
  }
  // Model patch: the target's aspect, area at most max_model_area, whole cells.
  const double f = std::min(1.0, std::sqrt(cfg.max_model_area / std::max(target_px.area(), 1.0)));
  model_px_ = {std::max(2, static_cast<int>(std::lround(target_px.width * f / kCell))) * kCell,
               std::max(2, static_cast<int>(std::lround(target_px.height * f / kCell))) * kCell};
  num_re_.release();
  num_im_.release();
  observe(bgr, center, target_px);
  learn(target_px, 1.0);
}

// One crop covering the largest sample at the largest size the caller may
// learn at (the guard beyond `target_px`), area-averaged to the model
// resolution of the middle scale when the target is larger than the model
// (never upsampled), and its orientation integral.
void ScaleFilter::observe(const cv::Mat& bgr, core::Point2 center, cv::Size2d target_px) {
  if (factors_.empty()) return;
  const double fmax = factors_.front() * (1.0 + cfg_.guard);
  const double hw = 0.5 * target_px.width * fmax + 2.0;  // + 2: gradient margin and rounding
  const double hh = 0.5 * target_px.height * fmax + 2.0;
  const cv::Rect region(static_cast<int>(std::floor(center.x_px - hw)),
                        static_cast<int>(std::floor(center.y_px - hh)),
                        static_cast<int>(std::ceil(2.0 * hw)) + 1, static_cast<int>(std::ceil(2.0 * hh)) + 1);
  const cv::Mat crop = crop_region(bgr, region, crop_);
  // Master px per source px.
  const double mx = std::min(1.0, model_px_.width / std::max(target_px.width, 1e-6));
  const double my = std::min(1.0, model_px_.height / std::max(target_px.height, 1e-6));
  cv::Mat master = crop;  // a view: never written to
  if (mx < 1.0 || my < 1.0) {
    const cv::Size master_size(std::max(3, static_cast<int>(std::lround(region.width * mx))),
                               std::max(3, static_cast<int>(std::lround(region.height * my))));
    cv::resize(crop, master_, master_size, 0.0, 0.0, cv::INTER_AREA);
    master = master_;
  }
  master_per_px_ = {static_cast<double>(master.cols) / region.width,  // exact resize ratios
                    static_cast<double>(master.rows) / region.height};
  center_in_master_ = {master_per_px_.width * (center.x_px - region.x),
                       master_per_px_.height * (center.y_px - region.y)};
  orientations_.compute(master, fhog_);
}

// One fHOG vector per scale (cells of the target box times the scale's factor,
// read from the orientation integral), windowed along the scale axis, DFT along it.
void ScaleFilter::spectra(cv::Size2d target_px) {
  const cv::Size grid(model_px_.width / kCell, model_px_.height / kCell);
  const int d = grid.area() * kFhogChannels;
  const int n = static_cast<int>(factors_.size());
  samples_.create(n, d, CV_32F);
  feats_.resize(kFhogChannels);
  for (auto& m : feats_) m.create(grid, CV_32F);
  for (int i = 0; i < n; ++i) {
    const double f = factors_[static_cast<std::size_t>(i)];
    const double fw = cfg_.width_share == 1.0 ? f : std::pow(f, cfg_.width_share);
    const cv::Size2d cell(master_per_px_.width * target_px.width * fw / grid.width,
                          master_per_px_.height * target_px.height * f / grid.height);
    const cv::Point2d origin(center_in_master_.x - 0.5 * cell.width * grid.width,
                             center_in_master_.y - 0.5 * cell.height * grid.height);
    orientations_.cell_histograms(origin, cell, grid, fhog_.hist);
    fhog_from_histograms(grid, fhog_, feats_);
    const float w = window_[static_cast<std::size_t>(i)];
    float* dst = samples_.ptr<float>(i);
    for (const auto& ch : feats_) {
      for (int r = 0; r < ch.rows; ++r) {
        const auto* src_row = ch.ptr<float>(r);
        for (int c = 0; c < ch.cols; ++c) *dst++ = w * src_row[c];
      }
    }
  }
  // DFT along the scale axis: frequency k of every feature is a weighted sum
  // of the S sample rows (contiguous, so the loops vectorise). It is the
  // matrix product cos x samples (and -sin x samples), but cv::gemm of the
  // K x S tables with the S x d samples measured 45 % slower (bench-track's
  // estimate + learn 1.37-1.47 vs 0.93-0.98 ms CPU at load 5, 2026-12-13).
  const int k_count = frequencies();
  spec_re_.create(k_count, d, CV_32F);
  spec_im_.create(k_count, d, CV_32F);
  for (int k = 0; k < k_count; ++k) {
    float* re = spec_re_.ptr<float>(k);
    float* im = spec_im_.ptr<float>(k);
    std::fill(re, re + d, 0.0F);
    std::fill(im, im + d, 0.0F);
    for (int i = 0; i < n; ++i) {
      const float c = cos_[static_cast<std::size_t>(k * n + i)];
      const float sn = -sin_[static_cast<std::size_t>(k * n + i)];
      const float* x = samples_.ptr<float>(i);
      for (int r = 0; r < d; ++r) {
        re[r] += c * x[r];
        im[r] += sn * x[r];
      }
    }
  }
}

void ScaleFilter::learn(cv::Size2d target_px, double rate) {
  if (factors_.empty() || rate <= 0.0 || orientations_.size().empty()) return;
  spectra(target_px);
  const int k_count = spec_re_.rows;
  const int d = spec_re_.cols;
  const bool replace = rate >= 1.0 || num_re_.empty();
  if (replace) {
    num_re_ = cv::Mat::zeros(k_count, d, CV_32F);  // zeros: 0 * uninitialised memory may be NaN
    num_im_ = cv::Mat::zeros(k_count, d, CV_32F);
    den_.assign(static_cast<std::size_t>(k_count), 0.0F);
  }
  const auto keep = static_cast<float>(replace ? 0.0 : 1.0 - rate);
  const auto take = static_cast<float>(replace ? 1.0 : rate);
  for (int k = 0; k < k_count; ++k) {
    const float yr = label_re_[static_cast<std::size_t>(k)];
    const float yi = label_im_[static_cast<std::size_t>(k)];
    const float* xr = spec_re_.ptr<float>(k);
    const float* xi = spec_im_.ptr<float>(k);
    float* nr = num_re_.ptr<float>(k);
    float* ni = num_im_.ptr<float>(k);
    // num = y^ . conj(x^), den = |x^|^2 summed over the features.
    for (int r = 0; r < d; ++r) {
      nr[r] = keep * nr[r] + take * (yr * xr[r] + yi * xi[r]);
      ni[r] = keep * ni[r] + take * (yi * xr[r] - yr * xi[r]);
    }
    const double energy = spec_re_.row(k).dot(spec_re_.row(k)) + spec_im_.row(k).dot(spec_im_.row(k));
    float& dn = den_[static_cast<std::size_t>(k)];
    dn = keep * dn + take * static_cast<float>(energy);
  }
}

double ScaleFilter::estimate(cv::Size2d target_px) {
  if (!valid() || orientations_.size().empty()) return 1.0;
  spectra(target_px);
  const int n = static_cast<int>(factors_.size());
  const int k_count = spec_re_.rows;
  // Response over the scales: the inverse DFT of sum_features(num . z^) / (den + lambda);
  // frequency k > 0 stands for itself and its conjugate S - k (real samples).
  response_.assign(static_cast<std::size_t>(n), 0.0F);
  for (int k = 0; k < k_count; ++k) {
    const cv::Mat ar = num_re_.row(k);
    const cv::Mat ai = num_im_.row(k);
    const cv::Mat zr = spec_re_.row(k);
    const cv::Mat zi = spec_im_.row(k);
    const double inv = 1.0 / (den_[static_cast<std::size_t>(k)] + cfg_.lambda);
    const double sr = (ar.dot(zr) - ai.dot(zi)) * inv;
    const double si = (ar.dot(zi) + ai.dot(zr)) * inv;
    const double twice = (k == 0 || 2 * k == n) ? 1.0 : 2.0;
    for (int i = 0; i < n; ++i) {
      // Re((sr + j si) e^(+2 pi j k i / S)) / S
      const double c = cos_[static_cast<std::size_t>(k * n + i)];
      const double sn = sin_[static_cast<std::size_t>(k * n + i)];
      response_[static_cast<std::size_t>(i)] += static_cast<float>(twice * (sr * c - si * sn) / n);
    }
  }
  const auto peak = std::max_element(response_.begin(), response_.end());
  const int i = static_cast<int>(peak - response_.begin());
  double index = i;
  // Parabola vertex through the peak and its neighbours (eq. 22).
  if (i > 0 && i + 1 < n) {
    const double ym = response_[static_cast<std::size_t>(i - 1)];
    const double y0 = response_[static_cast<std::size_t>(i)];
    const double yp = response_[static_cast<std::size_t>(i + 1)];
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
