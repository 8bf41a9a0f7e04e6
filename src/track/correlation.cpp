// SPDX-License-Identifier: Apache-2.0
#include "track/correlation.hpp"

#include <algorithm>
#include <cmath>

namespace followd::track {

void windowed_spectra(const std::vector<cv::Mat>& channels, const cv::Mat& window, std::vector<cv::Mat>& out,
                      cv::Mat& scratch) {
  out.resize(channels.size());
  for (std::size_t c = 0; c < channels.size(); ++c) {
    cv::multiply(channels[c], window, scratch);
    cv::dft(scratch, out[c], cv::DFT_COMPLEX_OUTPUT);
  }
}

double spectral_energy(const std::vector<cv::Mat>& spectra) {
  double e = 0.0;
  for (const auto& s : spectra) {
    const double n = static_cast<double>(s.total());
    e += cv::norm(s, cv::NORM_L2SQR) / n;
  }
  return e;
}

void kernel_correlation(const Kernel& kernel, const std::vector<cv::Mat>& xf, double xx,
                        const std::vector<cv::Mat>& zf, double zz, cv::Mat& kf, CorrelationScratch& s) {
  const cv::Size size = zf.front().size();
  s.sum.create(size, CV_32FC2);
  s.sum.setTo(cv::Scalar::all(0));
  for (std::size_t c = 0; c < zf.size() && c < xf.size(); ++c) {
    cv::mulSpectrums(zf[c], xf[c], s.product, 0, true);  // z^ . conj(x^)
    s.sum += s.product;
  }
  cv::dft(s.sum, s.spatial, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  const double numel = static_cast<double>(size.area()) * static_cast<double>(zf.size());
  switch (kernel.type) {
    case KernelType::gaussian: {
      // k = exp(-max(0, |x|^2 + |z|^2 - 2 x.z) / (sigma^2 N))
      const double inv = 1.0 / (kernel.sigma * kernel.sigma * numel);
      s.spatial.convertTo(s.spatial, CV_32F, -2.0, xx + zz);
      cv::max(s.spatial, 0.0, s.spatial);
      s.spatial.convertTo(s.spatial, CV_32F, -inv);
      cv::exp(s.spatial, s.spatial);
      break;
    }
    case KernelType::polynomial:
      s.spatial.convertTo(s.spatial, CV_32F, 1.0 / numel, kernel.poly_a);
      cv::pow(s.spatial, kernel.poly_b, s.spatial);
      break;
    case KernelType::linear:
      s.spatial.convertTo(s.spatial, CV_32F, 1.0 / numel);
      break;
  }
  cv::dft(s.spatial, kf, cv::DFT_COMPLEX_OUTPUT);
}

void train_alpha(const cv::Mat& yf, const cv::Mat& kf, double lambda, cv::Mat& alphaf) {
  alphaf.create(yf.size(), CV_32FC2);
  const auto l = static_cast<float>(lambda);
  for (int r = 0; r < yf.rows; ++r) {
    const auto* y = yf.ptr<cv::Vec2f>(r);
    const auto* k = kf.ptr<cv::Vec2f>(r);
    auto* a = alphaf.ptr<cv::Vec2f>(r);
    for (int c = 0; c < yf.cols; ++c) {
      const float kr = k[c][0] + l;
      const float ki = k[c][1];
      const float d = 1.0F / (kr * kr + ki * ki);
      a[c][0] = (y[c][0] * kr + y[c][1] * ki) * d;
      a[c][1] = (y[c][1] * kr - y[c][0] * ki) * d;
    }
  }
}

void response_map(const cv::Mat& alphaf, const cv::Mat& kzf, cv::Mat& response, cv::Mat& scratch) {
  cv::mulSpectrums(alphaf, kzf, scratch, 0, false);
  cv::dft(scratch, response, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
}

cv::Mat gaussian_label_spectrum(cv::Size grid, double sigma_cells) {
  cv::Mat y(grid, CV_32F);
  const double k = -0.5 / (sigma_cells * sigma_cells);
  for (int r = 0; r < grid.height; ++r) {
    const int dr = r <= grid.height / 2 ? r : r - grid.height;
    for (int c = 0; c < grid.width; ++c) {
      const int dc = c <= grid.width / 2 ? c : c - grid.width;
      y.at<float>(r, c) = static_cast<float>(std::exp(k * static_cast<double>(dr * dr + dc * dc)));
    }
  }
  cv::Mat yf;
  cv::dft(y, yf, cv::DFT_COMPLEX_OUTPUT);
  return yf;
}

namespace {
// Vertex offset of the parabola through (-1, l), (0, m), (1, r), in [-0.5, 0.5].
double parabola_offset(double l, double m, double r) {
  const double d = l - 2.0 * m + r;
  if (d >= 0.0) return 0.0;  // not a maximum
  return std::clamp(0.5 * (l - r) / d, -0.5, 0.5);
}
}  // namespace

Peak find_peak(const cv::Mat& response, int exclusion_cells) {
  Peak p;
  double max_v = 0.0;
  cv::Point loc;
  cv::minMaxLoc(response, nullptr, &max_v, nullptr, &loc);
  const int rows = response.rows;
  const int cols = response.cols;
  const auto at = [&](int r, int c) {
    return static_cast<double>(response.at<float>((r + rows) % rows, (c + cols) % cols));
  };
  p.value = max_v;
  double dx = static_cast<double>(loc.x);
  double dy = static_cast<double>(loc.y);
  if (cols >= 3) dx += parabola_offset(at(loc.y, loc.x - 1), max_v, at(loc.y, loc.x + 1));
  if (rows >= 3) dy += parabola_offset(at(loc.y - 1, loc.x), max_v, at(loc.y + 1, loc.x));
  if (dx > 0.5 * cols) dx -= cols;
  if (dy > 0.5 * rows) dy -= rows;
  p.dx_cells = dx;
  p.dy_cells = dy;

  // Sidelobe statistics: everything but the exclusion window (wrapping).
  double sum = 0.0;
  double sum2 = 0.0;
  for (int r = 0; r < rows; ++r) {
    const float* row = response.ptr<float>(r);
    for (int c = 0; c < cols; ++c) {
      sum += row[c];
      sum2 += static_cast<double>(row[c]) * row[c];
    }
  }
  double n = static_cast<double>(rows) * cols;
  const int er = std::min(exclusion_cells, (rows - 1) / 2);
  const int ec = std::min(exclusion_cells, (cols - 1) / 2);
  for (int r = -er; r <= er; ++r) {
    for (int c = -ec; c <= ec; ++c) {
      const double v = at(loc.y + r, loc.x + c);
      sum -= v;
      sum2 -= v * v;
      n -= 1.0;
    }
  }
  if (n >= 2.0) {
    const double mean = sum / n;
    const double var = std::max(sum2 / n - mean * mean, 0.0);
    p.psr = (max_v - mean) / std::sqrt(var + 1e-12);
  }
  return p;
}

}  // namespace followd::track
