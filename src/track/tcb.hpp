// SPDX-License-Identifier: Apache-2.0
#pragma once
// Feature stability map (method.md 1.2) and target contour band with its
// screening mask m_p (method.md 1.3), all in the sample's coordinates on a
// work grid of 2x2 units per feature cell.
#include <deque>
#include <vector>

#include <opencv2/core.hpp>

#include "core/fields.hpp"

namespace followd::track {

struct TcbParams {
  std::int64_t history_frames = 3;    ///< frames n of the time term (eq. 1, 3)
  double time_weight = 1.0;           ///< weight of the time term against the scale term (eq. 3)
  double ridge_quantile = 0.7;        ///< ridge points: local maxima of D_F above this quantile (1.3 step 1)
  double sector_radius_factor = 1.5;  ///< r_phi = factor * r, r the nearest ridge distance (1.3 step 2)
  std::int64_t length_levels = 3;     ///< length levels between L_min and L_max (eq. 5)
  double band_level =
      0.5;  ///< epsilon_D: band grows along normals while D_F >= level * ridge value (1.3 step 4)
  double min_band_units = 1.0;  ///< epsilon_w: band width floor, work units (half cells)
  std::int64_t reextract_frames =
      10;  ///< full extraction every k frames, normal update in between (1.3 step 5)
  double normal_search_units = 2.0;  ///< update: search range along normals (1.3 step 5)
  double min_area_fraction = 0.3;    ///< an extracted region must cover this fraction of the target box
  double max_area_fraction = 2.0;    ///< ... and at most this multiple
  double smooth_units = 1.0;         ///< Gaussian smoothing of the mask (1.3 step 6)
  bool basin_chains = true;          ///< also offer the boundary of the low-D_F basin around the centre as
                                     ///< chains (1.3 step 2: ridge chains fail on textured backgrounds)
};

void describe(core::FieldVisitor& f, TcbParams& p);

/// D_F = sum_l ||F_l - F_{l+1}|| + time_weight * sum_n w_n ||F_mid^t - F_mid^{t-n}||,
/// F_l the mean Lab colour over squares of side 1, 3, 7 units.
class StabilityMap {
 public:
  void reset() { history_.clear(); }
  /// `lab` is CV_32FC3 on the work grid, the tracked sample (target aligned).
  void push(const cv::Mat& lab, const TcbParams& p);
  [[nodiscard]] const cv::Mat& map() const noexcept { return map_; }
  [[nodiscard]] std::size_t frames() const noexcept { return history_.size(); }

 private:
  std::deque<cv::Mat> history_;  // F_mid of recent frames, newest first
  cv::Mat map_;
};

/// The target contour band: main curve (closed polygon, work units) + width.
struct ContourBand {
  std::vector<cv::Point2f> curve;
  float width_units = 1.0F;
  bool from_prior = true;
};

/// Person-shaped prior (head disc on a body ellipse) for tall targets, an
/// ellipse otherwise, centred on the work grid, `target` in work units.
[[nodiscard]] ContourBand prior_band(cv::Size work, cv::Size2d target);

/// Full extraction (1.3 steps 1-4); false when no chain passes the rules.
[[nodiscard]] bool extract_band(const cv::Mat& df, cv::Size2d target, const TcbParams& p, ContourBand& out);

/// Per-frame update (1.3 step 5): each curve point moves to the strongest
/// D_F along its normal within the search range.
void update_band(const cv::Mat& df, const TcbParams& p, ContourBand& band);

/// m_p on the feature grid: 1 inside, falling across the band to `floor`.
[[nodiscard]] cv::Mat render_mask(const ContourBand& band, cv::Size work, cv::Size grid, double floor,
                                  double smooth_units);

}  // namespace followd::track
