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
  std::vector<float> block;             // 2x2 blocks of cells: inverse norm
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

inline constexpr int kOrientationBins = 18;  ///< fHOG's signed orientation bins (20 degrees each)

/// fHOG's per-pixel orientation votes of an 8-bit BGR image (as in
/// extract_features: central differences of the strongest colour channel,
/// 18 signed bins, linear in angle) summed into one integral image per bin.
/// The histogram of any axis-aligned rectangle at a sub-pixel position is
/// then 4 bilinear look-ups per bin, which is the exact area integral of the
/// votes (continuous in the rectangle's size). The scale filter reads S
/// sizes of one crop this way instead of resampling the crop S times and
/// taking fHOG of each (bench-track's scale filter estimate + learn:
/// 2.7 -> 0.7 ms for a 40x80 px target at load ~5).
class OrientationIntegral {
 public:
  /// Votes of the pixels with a full 3x3 neighbourhood; the 1 px border votes nothing.
  void compute(const cv::Mat& bgr, FhogScratch& scratch);
  [[nodiscard]] cv::Size size() const noexcept { return size_; }
  /// Cell histograms (grid.area() x 18, cells row-major: the layout of
  /// fhog_from_histograms) of the grid of cells `cell` px wide and high whose
  /// top-left corner is `origin`, in edge coordinates (pixel (0, 0) covers
  /// [0, 1) x [0, 1)). Parts outside the image count as no votes.
  void cell_histograms(cv::Point2d origin, cv::Size2d cell, cv::Size grid, std::vector<float>& hist) const;

 private:
  cv::Size size_{};
  std::vector<float> sums_;             // (rows + 1) x (cols + 1) x 18
  mutable std::vector<float> corners_;  // (grid rows + 1) x (grid cols + 1) x 18 scratch
};

/// Felzenszwalb's block normalisation and truncation of the cell histograms
/// in `scratch.hist` (grid.area() x 18) into the 31 fHOG channels
/// (out[0..30], CV_32F of grid size, allocated by the caller).
void fhog_from_histograms(cv::Size grid, FhogScratch& scratch, std::vector<cv::Mat>& out);

}  // namespace followd::track
