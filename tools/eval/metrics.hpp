// SPDX-License-Identifier: Apache-2.0
#pragma once
// OTB one-pass scoring (../shared/data/README.md "How to score").
#include <vector>

#include "core/geometry.hpp"

namespace followd::eval {

struct Scores {
  double prec20 = 0.0;   ///< fraction of frames with centre error <= 20 px
  double auc = 0.0;      ///< mean success rate over IoU thresholds 0, 0.05, ..., 1
  double scale25 = 0.0;  ///< fraction with max(|w - w_gt|, |h - h_gt|) <= 25 px
  double fps = 0.0;      ///< frames per second of update()
};

/// Precision curve thresholds 0..50 px (51 values) and success thresholds
/// 0..1 by 0.05 (21 values), as in the OTB plots.
struct Curves {
  std::vector<double> precision;
  std::vector<double> success;
};

/// Invalid output boxes count as the previous frame's box (README).
[[nodiscard]] std::vector<core::Box> sanitize(const std::vector<core::Box>& boxes);
[[nodiscard]] Curves curves(const std::vector<core::Box>& boxes, const std::vector<core::Box>& truth);
[[nodiscard]] Scores score(const std::vector<core::Box>& boxes, const std::vector<core::Box>& truth);
/// Mean of the curves, sequence by sequence.
[[nodiscard]] Curves mean_curves(const std::vector<Curves>& all);

}  // namespace followd::eval
