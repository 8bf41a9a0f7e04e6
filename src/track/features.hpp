// SPDX-License-Identifier: Apache-2.0
#pragma once
// Feature channels of a sample (method.md 1.1): Felzenszwalb-style fHOG
// (31 channels on cells of `cell_px`) plus optional Lab colour averaged per
// cell. Every channel is a CV_32F matrix of grid size; buffers are reused
// between calls of the same size, so the steady state does not allocate.
#include <vector>

#include <opencv2/core.hpp>

#include "track/colour_histogram.hpp"

namespace followd::track {

inline constexpr int kFhogChannels = 31;
inline constexpr int kColourChannels = 3;

struct FeatureConfig {
  int cell_px = 4;
  bool use_colour = true;
  float colour_weight = 0.5F;
  bool use_histogram = true;  ///< one channel of P(target | colour) - 0.5 per cell
  float histogram_weight = 1.0F;
  [[nodiscard]] int channels() const noexcept {
    return kFhogChannels + (use_colour ? kColourChannels : 0) + (use_histogram ? 1 : 0);
  }
};

/// Scratch space for fhog(); keep one per thread.
struct FhogScratch {
  std::vector<float> hist;              // cells x 18 orientation bins
  std::vector<float> norm;              // cells: gradient energy
  std::vector<int> col_cell;            // per pixel column: first cell it votes into
  std::vector<float> col_w0, col_w1;    // its weights for that cell and the next
  std::vector<float> gx, gy, mag, ang;  // one row of gradients
  cv::Mat lab;
  cv::Mat lab_cells;
};

/// `patch` is 8-bit BGR of size (cols*cell + 2) x (rows*cell + 2): one pixel
/// of margin on every side so that gradients exist at the grid border.
/// Writes cfg.channels() matrices of rows x cols into `out`; the histogram
/// channel (last) comes from `colour` (neutral zeros when it is empty).
void extract_features(const cv::Mat& patch, cv::Size grid, const FeatureConfig& cfg,
                      const ColourHistogram& colour, std::vector<cv::Mat>& out, FhogScratch& scratch);

}  // namespace followd::track
