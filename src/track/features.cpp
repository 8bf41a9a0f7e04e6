// SPDX-License-Identifier: Apache-2.0
#include "track/features.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/core/hal/hal.hpp>
#include <opencv2/imgproc.hpp>

namespace followd::track {
namespace {

constexpr int kSensitiveBins = kOrientationBins;  // 0..360 degrees, 20 degrees each
constexpr int kInsensitiveBins = 9;               // 0..180 degrees
constexpr float kTruncation = 0.2F;               // Felzenszwalb's clipping of normalised bins
constexpr float kTextureScale = 0.2357F;          // 1/sqrt(18): texture channels in the same range

// Gradients of pixels 1..w of the BGR row `mid` (rows `up`, `down` above and
// below): per pixel the central differences of the colour channel with the
// largest magnitude (ties: the first channel); magnitude into s.mag[x - 1],
// angle in degrees [0, 360) into s.ang[x - 1].
void gradient_row(const std::uint8_t* up, const std::uint8_t* mid, const std::uint8_t* down, int w,
                  FhogScratch& s) {
  const auto uw = static_cast<std::size_t>(w);
  s.gx.resize(uw);
  s.gy.resize(uw);
  s.mag.resize(uw);
  s.ang.resize(uw);
  for (int x = 0; x < w; ++x) {
    const int c3 = 3 * (x + 1);
    int best = -1;
    int bx = 0;
    int by = 0;
    for (int c = 0; c < 3; ++c) {
      const int dx = static_cast<int>(mid[c3 + 3 + c]) - static_cast<int>(mid[c3 - 3 + c]);
      const int dy = static_cast<int>(down[c3 + c]) - static_cast<int>(up[c3 + c]);
      const int m = dx * dx + dy * dy;
      if (m > best) {
        best = m;
        bx = dx;
        by = dy;
      }
    }
    const auto ux = static_cast<std::size_t>(x);
    s.gx[ux] = static_cast<float>(bx);
    s.gy[ux] = static_cast<float>(by);
    s.mag[ux] = std::sqrt(static_cast<float>(best));
  }
  cv::hal::fastAtan32f(s.gy.data(), s.gx.data(), s.ang.data(), w, true);
}

// Orientation histograms with bilinear spatial and linear angular voting.
// Per pixel: the gradient of the colour channel with the largest magnitude
// (ties: the first channel). Done a row at a time so that magnitude and
// angle run as array operations; the spatial weights depend only on the
// column and are computed once per call.
void cell_histograms(const cv::Mat& patch, cv::Size grid, int cell, FhogScratch& s) {
  const int cols = grid.width;
  const int rows = grid.height;
  s.hist.assign(static_cast<std::size_t>(cols * rows * kSensitiveBins), 0.0F);
  const int w = cols * cell;
  const int h = rows * cell;
  const auto uw = static_cast<std::size_t>(w);
  const float inv_cell = 1.0F / static_cast<float>(cell);
  const float bins_per_degree = static_cast<float>(kSensitiveBins) / 360.0F;
  // Column x votes into cells ix (weight 1 - w1) and ix + 1 (weight w1);
  // stored as its first in-grid cell col_cell with weight col_w0 and the
  // next one with col_w1 (0 when that one is outside the grid).
  s.col_cell.resize(uw);
  s.col_w0.resize(uw);
  s.col_w1.resize(uw);
  for (int x = 0; x < w; ++x) {
    const float fx = (static_cast<float>(x) + 0.5F) * inv_cell - 0.5F;
    const int ix = static_cast<int>(std::floor(fx));
    const float w1 = fx - static_cast<float>(ix);
    const auto ux = static_cast<std::size_t>(x);
    if (ix < 0) {
      s.col_cell[ux] = 0;
      s.col_w0[ux] = w1;
      s.col_w1[ux] = 0.0F;
    } else {
      s.col_cell[ux] = ix;
      s.col_w0[ux] = 1.0F - w1;
      s.col_w1[ux] = ix + 1 < cols ? w1 : 0.0F;
    }
  }
  for (int y = 0; y < h; ++y) {
    gradient_row(patch.ptr<std::uint8_t>(y), patch.ptr<std::uint8_t>(y + 1), patch.ptr<std::uint8_t>(y + 2),
                 w, s);
    const float fy = (static_cast<float>(y) + 0.5F) * inv_cell - 0.5F;
    const int iy = static_cast<int>(std::floor(fy));
    const float wy1 = fy - static_cast<float>(iy);
    const float wy0 = 1.0F - wy1;
    float* row0 = iy >= 0 ? &s.hist[static_cast<std::size_t>(iy * cols * kSensitiveBins)] : nullptr;
    float* row1 =
        iy + 1 < rows ? &s.hist[static_cast<std::size_t>((iy + 1) * cols * kSensitiveBins)] : nullptr;
    for (int x = 0; x < w; ++x) {
      const auto ux = static_cast<std::size_t>(x);
      const float mag = s.mag[ux];
      if (mag <= 0.0F) continue;
      const float ang = s.ang[ux] * bins_per_degree;  // [0, 18]
      int b0 = static_cast<int>(ang);
      const float wb1 = ang - static_cast<float>(b0);
      b0 %= kSensitiveBins;
      const int b1 = (b0 + 1) % kSensitiveBins;
      const float m0 = mag * (1.0F - wb1);
      const float m1 = mag * wb1;
      const std::size_t c0 = static_cast<std::size_t>(s.col_cell[ux] * kSensitiveBins);
      const float wx0 = s.col_w0[ux];
      const float wx1 = s.col_w1[ux];
      for (float* r : {row0, row1}) {
        if (r == nullptr) continue;
        const float wy = r == row0 ? wy0 : wy1;
        float* h0 = r + c0;
        const float a = wy * wx0;
        h0[b0] += a * m0;
        h0[b1] += a * m1;
        if (wx1 > 0.0F) {
          float* h1 = h0 + kSensitiveBins;
          const float b = wy * wx1;
          h1[b0] += b * m0;
          h1[b1] += b * m1;
        }
      }
    }
  }
}

}  // namespace

void fhog_from_histograms(cv::Size grid, FhogScratch& s, std::vector<cv::Mat>& out) {
  const std::vector<float>& hist = s.hist;
  std::vector<float>& norm = s.norm;
  const int cols = grid.width;
  const int rows = grid.height;
  const auto idx = [cols](int r, int c) { return static_cast<std::size_t>(r * cols + c); };
  norm.assign(static_cast<std::size_t>(cols * rows), 0.0F);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const float* h = &hist[idx(r, c) * kSensitiveBins];
      float e = 0.0F;
      for (int b = 0; b < kInsensitiveBins; ++b) {
        const float v = h[b] + h[b + kInsensitiveBins];
        e += v * v;
      }
      norm[idx(r, c)] = e;
    }
  }
  // Inverse norm of every 2x2 block of cells, block (i, j) holding the
  // cells (i - 1 .. i, j - 1 .. j) clamped to the grid, so cell (r, c) lies in
  // the blocks (r, c), (r, c + 1), (r + 1, c), (r + 1, c + 1): one square root
  // per block instead of four per cell.
  const auto energy = [&](int r, int c) {
    r = std::clamp(r, 0, rows - 1);
    c = std::clamp(c, 0, cols - 1);
    return norm[idx(r, c)];
  };
  constexpr float kEps = 1e-4F;
  const int bcols = cols + 1;
  std::vector<float>& inv = s.block;
  inv.resize(static_cast<std::size_t>((rows + 1) * bcols));
  for (int i = 0; i <= rows; ++i) {
    for (int j = 0; j <= cols; ++j) {
      const float e = energy(i - 1, j - 1) + energy(i - 1, j) + energy(i, j - 1) + energy(i, j);
      inv[static_cast<std::size_t>(i * bcols + j)] = 1.0F / std::sqrt(e + kEps);
    }
  }
  float* dst[kFhogChannels];
  float v[4][kSensitiveBins];
  for (int r = 0; r < rows; ++r) {
    for (int ch = 0; ch < kFhogChannels; ++ch) dst[ch] = out[static_cast<std::size_t>(ch)].ptr<float>(r);
    for (int c = 0; c < cols; ++c) {
      const float* top = &inv[static_cast<std::size_t>(r * bcols + c)];
      const float n[4] = {top[0], top[1], top[bcols], top[bcols + 1]};
      const float* h = &hist[idx(r, c) * kSensitiveBins];
      for (int j = 0; j < 4; ++j) {
        for (int b = 0; b < kSensitiveBins; ++b) v[j][b] = std::min(h[b] * n[j], kTruncation);
      }
      for (int b = 0; b < kSensitiveBins; ++b) dst[b][c] = 0.5F * (v[0][b] + v[1][b] + v[2][b] + v[3][b]);
      for (int b = 0; b < kInsensitiveBins; ++b) {
        const float hv = h[b] + h[b + kInsensitiveBins];
        float sum = 0.0F;
        for (int j = 0; j < 4; ++j) sum += std::min(hv * n[j], kTruncation);
        dst[kSensitiveBins + b][c] = 0.5F * sum;
      }
      for (int j = 0; j < 4; ++j) {
        float texture = 0.0F;
        for (int b = 0; b < kSensitiveBins; ++b) texture += v[j][b];
        dst[kSensitiveBins + kInsensitiveBins + j][c] = kTextureScale * texture;
      }
    }
  }
}

namespace {

void colour_channels(const cv::Mat& patch, cv::Size grid, int cell, float weight, std::vector<cv::Mat>& out,
                     FhogScratch& s) {
  const cv::Mat inner = patch(cv::Rect(1, 1, grid.width * cell, grid.height * cell));
  cv::cvtColor(inner, s.lab, cv::COLOR_BGR2Lab);
  cv::resize(s.lab, s.lab_cells, grid, 0.0, 0.0, cv::INTER_AREA);
  const float scale = weight / 255.0F;
  for (int r = 0; r < grid.height; ++r) {
    const auto* src = s.lab_cells.ptr<cv::Vec3b>(r);
    for (int k = 0; k < kColourChannels; ++k) {
      auto* dst = out[static_cast<std::size_t>(kFhogChannels + k)].ptr<float>(r);
      for (int c = 0; c < grid.width; ++c) {
        dst[c] = (static_cast<float>(src[c][k]) - 128.0F) * scale;
      }
    }
  }
}

}  // namespace

void extract_features(const cv::Mat& patch, cv::Size grid, const FeatureConfig& cfg,
                      const ColourHistogram& colour, std::vector<cv::Mat>& out, FhogScratch& scratch) {
  out.resize(static_cast<std::size_t>(cfg.channels()));
  for (auto& m : out) m.create(grid, CV_32F);
  cell_histograms(patch, grid, cfg.cell_px, scratch);
  fhog_from_histograms(grid, scratch, out);
  if (cfg.use_colour) colour_channels(patch, grid, cfg.cell_px, cfg.colour_weight, out, scratch);
  if (cfg.use_histogram) {
    const cv::Mat inner = patch(cv::Rect(1, 1, grid.width * cfg.cell_px, grid.height * cfg.cell_px));
    colour.cell_likelihood(inner, grid, cfg.cell_px, cfg.histogram_weight, out.back());
  }
}

void OrientationIntegral::compute(const cv::Mat& bgr, FhogScratch& scratch) {
  size_ = bgr.size();
  const int cols = bgr.cols;
  const int rows = bgr.rows;
  const auto stride = static_cast<std::size_t>(cols + 1) * kSensitiveBins;  // one row of sums
  sums_.assign(static_cast<std::size_t>(rows + 1) * stride, 0.0F);
  const float bins_per_degree = static_cast<float>(kSensitiveBins) / 360.0F;
  float acc[kSensitiveBins];
  for (int y = 0; y < rows; ++y) {
    std::fill(std::begin(acc), std::end(acc), 0.0F);
    const bool interior = y >= 1 && y + 1 < rows && cols >= 3;
    if (interior) {
      gradient_row(bgr.ptr<std::uint8_t>(y - 1), bgr.ptr<std::uint8_t>(y), bgr.ptr<std::uint8_t>(y + 1),
                   cols - 2, scratch);
    }
    const float* above = &sums_[static_cast<std::size_t>(y) * stride];
    float* here = &sums_[static_cast<std::size_t>(y + 1) * stride];
    for (int x = 0; x < cols; ++x) {
      if (interior && x >= 1 && x + 1 < cols) {
        const auto ux = static_cast<std::size_t>(x - 1);
        const float mag = scratch.mag[ux];
        if (mag > 0.0F) {
          const float ang = scratch.ang[ux] * bins_per_degree;  // [0, 18]
          int b0 = static_cast<int>(ang);
          const float wb1 = ang - static_cast<float>(b0);
          b0 %= kSensitiveBins;
          acc[b0] += mag * (1.0F - wb1);
          acc[(b0 + 1) % kSensitiveBins] += mag * wb1;
        }
      }
      const std::size_t o = static_cast<std::size_t>(x + 1) * kSensitiveBins;
      for (int b = 0; b < kSensitiveBins; ++b) {
        here[o + static_cast<std::size_t>(b)] = above[o + static_cast<std::size_t>(b)] + acc[b];
      }
    }
  }
}

void OrientationIntegral::cell_histograms(cv::Point2d origin, cv::Size2d cell, cv::Size grid,
                                          std::vector<float>& hist) const {
  const int gc = grid.width;
  const int gr = grid.height;
  const auto stride = static_cast<std::size_t>(size_.width + 1) * kSensitiveBins;
  corners_.resize(static_cast<std::size_t>((gc + 1) * (gr + 1)) * kSensitiveBins);
  // Bilinear look-up of the sums at edge coordinate (x, y), clamped to the
  // image: the area integral of the votes over [0, x) x [0, y).
  const auto split = [](double v, int n, int& i, float& frac) {
    v = std::clamp(v, 0.0, static_cast<double>(n));
    i = std::min(static_cast<int>(v), std::max(n - 1, 0));
    frac = static_cast<float>(v - i);
  };
  for (int l = 0; l <= gr; ++l) {
    int yi = 0;
    float fy = 0.0F;
    split(origin.y + l * cell.height, size_.height, yi, fy);
    const float* r0 = &sums_[static_cast<std::size_t>(yi) * stride];
    const float* r1 = r0 + stride;
    for (int j = 0; j <= gc; ++j) {
      int xi = 0;
      float fx = 0.0F;
      split(origin.x + j * cell.width, size_.width, xi, fx);
      const std::size_t o = static_cast<std::size_t>(xi) * kSensitiveBins;
      const float w00 = (1.0F - fx) * (1.0F - fy);
      const float w01 = fx * (1.0F - fy);
      const float w10 = (1.0F - fx) * fy;
      const float w11 = fx * fy;
      float* c = &corners_[static_cast<std::size_t>(l * (gc + 1) + j) * kSensitiveBins];
      for (int b = 0; b < kSensitiveBins; ++b) {
        const auto ub = static_cast<std::size_t>(b);
        c[b] = w00 * r0[o + ub] + w01 * r0[o + kSensitiveBins + ub] + w10 * r1[o + ub] +
               w11 * r1[o + kSensitiveBins + ub];
      }
    }
  }
  hist.resize(static_cast<std::size_t>(gc * gr) * kSensitiveBins);
  for (int r = 0; r < gr; ++r) {
    for (int c = 0; c < gc; ++c) {
      const float* a = &corners_[static_cast<std::size_t>(r * (gc + 1) + c) * kSensitiveBins];
      const float* b = a + kSensitiveBins;                                     // (r, c + 1)
      const float* d = a + static_cast<std::size_t>(gc + 1) * kSensitiveBins;  // (r + 1, c)
      const float* e = d + kSensitiveBins;                                     // (r + 1, c + 1)
      float* h = &hist[static_cast<std::size_t>(r * gc + c) * kSensitiveBins];
      for (int k = 0; k < kSensitiveBins; ++k) h[k] = std::max(e[k] - b[k] - d[k] + a[k], 0.0F);
    }
  }
}

}  // namespace followd::track
