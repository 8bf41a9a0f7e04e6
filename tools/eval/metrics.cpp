// SPDX-License-Identifier: Apache-2.0
#include "metrics.hpp"

#include <algorithm>
#include <cmath>

namespace followd::eval {

namespace {
constexpr int kPrecisionThresholds = 51;  // 0..50 px
constexpr int kSuccessThresholds = 21;    // 0, 0.05, ..., 1
}  // namespace

std::vector<core::Box> sanitize(const std::vector<core::Box>& boxes) {
  std::vector<core::Box> out = boxes;
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (!out[k].valid()) out[k] = k > 0 ? out[k - 1] : core::Box{};
  }
  return out;
}

Curves curves(const std::vector<core::Box>& boxes, const std::vector<core::Box>& truth) {
  const std::vector<core::Box> b = sanitize(boxes);
  const std::size_t n = std::min(b.size(), truth.size());
  Curves c;
  c.precision.assign(kPrecisionThresholds, 0.0);
  c.success.assign(kSuccessThresholds, 0.0);
  if (n == 0) return c;
  for (std::size_t k = 0; k < n; ++k) {
    const double err = b[k].valid() ? core::center_distance_px(b[k], truth[k]) : 1e9;
    const double ov = core::iou(b[k], truth[k]);
    for (int t = 0; t < kPrecisionThresholds; ++t) {
      if (err <= static_cast<double>(t)) c.precision[static_cast<std::size_t>(t)] += 1.0;
    }
    for (int t = 0; t < kSuccessThresholds; ++t) {
      // "exceeds the threshold": strictly greater, as OTB's success plot.
      if (ov > 0.05 * t) c.success[static_cast<std::size_t>(t)] += 1.0;
    }
  }
  for (auto& v : c.precision) v /= static_cast<double>(n);
  for (auto& v : c.success) v /= static_cast<double>(n);
  return c;
}

Scores score(const std::vector<core::Box>& boxes, const std::vector<core::Box>& truth) {
  const Curves c = curves(boxes, truth);
  Scores s;
  s.prec20 = c.precision[20];
  double sum = 0.0;
  for (double v : c.success) sum += v;
  s.auc = sum / static_cast<double>(c.success.size());
  const std::vector<core::Box> b = sanitize(boxes);
  const std::size_t n = std::min(b.size(), truth.size());
  std::size_t ok = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (b[k].valid() &&
        std::max(std::abs(b[k].w_px - truth[k].w_px), std::abs(b[k].h_px - truth[k].h_px)) <= 25.0) {
      ++ok;
    }
  }
  s.scale25 = n > 0 ? static_cast<double>(ok) / static_cast<double>(n) : 0.0;
  return s;
}

Curves mean_curves(const std::vector<Curves>& all) {
  Curves m;
  m.precision.assign(kPrecisionThresholds, 0.0);
  m.success.assign(kSuccessThresholds, 0.0);
  if (all.empty()) return m;
  for (const auto& c : all) {
    for (std::size_t i = 0; i < m.precision.size(); ++i) m.precision[i] += c.precision[i];
    for (std::size_t i = 0; i < m.success.size(); ++i) m.success[i] += c.success[i];
  }
  for (auto& v : m.precision) v /= static_cast<double>(all.size());
  for (auto& v : m.success) v /= static_cast<double>(all.size());
  return m;
}

}  // namespace followd::eval
