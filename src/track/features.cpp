// SPDX-License-Identifier: Apache-2.0
#include "track/features.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace followd::track {
namespace {

constexpr int kSensitiveBins = 18;        // 0..360 degrees, 20 degrees each
constexpr int kInsensitiveBins = 9;       // 0..180 degrees
constexpr float kTruncation = 0.2F;       // Felzenszwalb's clipping of normalised bins
constexpr float kTextureScale = 0.2357F;  // 1/sqrt(18): texture channels in the same range

// Gradient of the colour channel with the largest magnitude at (x, y).
inline void colour_gradient(const cv::Mat& img, int x, int y, float& gx, float& gy) {
  const auto* up = img.ptr<cv::Vec3b>(y - 1);
  const auto* mid = img.ptr<cv::Vec3b>(y);
  const auto* down = img.ptr<cv::Vec3b>(y + 1);
  float best = -1.0F;
  for (int c = 0; c < 3; ++c) {
    const float dx = static_cast<float>(mid[x + 1][c]) - static_cast<float>(mid[x - 1][c]);
    const float dy = static_cast<float>(down[x][c]) - static_cast<float>(up[x][c]);
    const float m = dx * dx + dy * dy;
    if (m > best) {
      best = m;
      gx = dx;
      gy = dy;
    }
  }
}

// Orientation histograms with bilinear spatial and linear angular voting.
void cell_histograms(const cv::Mat& patch, cv::Size grid, int cell, std::vector<float>& hist) {
  const int cols = grid.width;
  const int rows = grid.height;
  hist.assign(static_cast<std::size_t>(cols * rows * kSensitiveBins), 0.0F);
  const int w = cols * cell;
  const int h = rows * cell;
  const float inv_cell = 1.0F / static_cast<float>(cell);
  const float bins_per_degree = static_cast<float>(kSensitiveBins) / 360.0F;
  for (int y = 0; y < h; ++y) {
    const float fy = (static_cast<float>(y) + 0.5F) * inv_cell - 0.5F;
    const int iy = static_cast<int>(std::floor(fy));
    const float wy1 = fy - static_cast<float>(iy);
    const float wy0 = 1.0F - wy1;
    for (int x = 0; x < w; ++x) {
      float gx = 0.0F;
      float gy = 0.0F;
      colour_gradient(patch, x + 1, y + 1, gx, gy);
      const float mag = std::sqrt(gx * gx + gy * gy);
      if (mag <= 0.0F) continue;
      const float ang = cv::fastAtan2(gy, gx) * bins_per_degree;  // [0, 18)
      int b0 = static_cast<int>(ang);
      const float wb1 = ang - static_cast<float>(b0);
      b0 %= kSensitiveBins;
      const int b1 = (b0 + 1) % kSensitiveBins;
      const float fx = (static_cast<float>(x) + 0.5F) * inv_cell - 0.5F;
      const int ix = static_cast<int>(std::floor(fx));
      const float wx1 = fx - static_cast<float>(ix);
      const float wx0 = 1.0F - wx1;
      const float m0 = mag * (1.0F - wb1);
      const float m1 = mag * wb1;
      const int cys[2] = {iy, iy + 1};
      const float wys[2] = {wy0, wy1};
      const int cxs[2] = {ix, ix + 1};
      const float wxs[2] = {wx0, wx1};
      for (int j = 0; j < 2; ++j) {
        if (cys[j] < 0 || cys[j] >= rows) continue;
        for (int i = 0; i < 2; ++i) {
          if (cxs[i] < 0 || cxs[i] >= cols) continue;
          const float wgt = wys[j] * wxs[i];
          float* hcell = &hist[static_cast<std::size_t>((cys[j] * cols + cxs[i]) * kSensitiveBins)];
          hcell[b0] += wgt * m0;
          hcell[b1] += wgt * m1;
        }
      }
    }
  }
}

void fhog_channels(cv::Size grid, const std::vector<float>& hist, std::vector<float>& norm,
                   std::vector<cv::Mat>& out) {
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
  const auto energy = [&](int r, int c) {
    r = std::clamp(r, 0, rows - 1);
    c = std::clamp(c, 0, cols - 1);
    return norm[idx(r, c)];
  };
  constexpr float kEps = 1e-4F;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      // The four 2x2 blocks of cells that contain cell (r, c).
      float n[4];
      int k = 0;
      for (int dr = -1; dr <= 0; ++dr) {
        for (int dc = -1; dc <= 0; ++dc) {
          const float s = energy(r + dr, c + dc) + energy(r + dr, c + dc + 1) + energy(r + dr + 1, c + dc) +
                          energy(r + dr + 1, c + dc + 1);
          n[k++] = 1.0F / std::sqrt(s + kEps);
        }
      }
      const float* h = &hist[idx(r, c) * kSensitiveBins];
      float texture[4] = {0.0F, 0.0F, 0.0F, 0.0F};
      for (int b = 0; b < kSensitiveBins; ++b) {
        float sum = 0.0F;
        for (int j = 0; j < 4; ++j) {
          const float v = std::min(h[b] * n[j], kTruncation);
          sum += v;
          texture[j] += v;
        }
        out[static_cast<std::size_t>(b)].at<float>(r, c) = 0.5F * sum;
      }
      for (int b = 0; b < kInsensitiveBins; ++b) {
        const float hv = h[b] + h[b + kInsensitiveBins];
        float sum = 0.0F;
        for (int j = 0; j < 4; ++j) sum += std::min(hv * n[j], kTruncation);
        out[static_cast<std::size_t>(kSensitiveBins + b)].at<float>(r, c) = 0.5F * sum;
      }
      for (int j = 0; j < 4; ++j) {
        out[static_cast<std::size_t>(kSensitiveBins + kInsensitiveBins + j)].at<float>(r, c) =
            kTextureScale * texture[j];
      }
    }
  }
}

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
  cell_histograms(patch, grid, cfg.cell_px, scratch.hist);
  fhog_channels(grid, scratch.hist, scratch.norm, out);
  if (cfg.use_colour) colour_channels(patch, grid, cfg.cell_px, cfg.colour_weight, out, scratch);
  if (cfg.use_histogram) {
    const cv::Mat inner = patch(cv::Rect(1, 1, grid.width * cfg.cell_px, grid.height * cfg.cell_px));
    colour.cell_likelihood(inner, grid, cfg.cell_px, cfg.histogram_weight, out.back());
  }
}

}  // namespace followd::track
