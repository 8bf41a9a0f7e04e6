// SPDX-License-Identifier: Apache-2.0
#pragma once
// Summary statistics of measurement series for the offline tools (eval,
// simulator metrics, detector and presence evaluations). Not for the
// real-time path: it copies and sorts (core::LatencyHistogram is the
// real-time one).
#include <algorithm>
#include <cstddef>
#include <vector>

namespace followd::core {

/// The q-quantile (q in [0, 1], clamped) of `values` by the nearest rank of
/// q * (n - 1), rounded; 0 for an empty series. percentile(v, 0.5) is the
/// median (the upper one of an even count), percentile(v, 1) the maximum.
[[nodiscard]] inline double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double last = static_cast<double>(values.size() - 1);
  const double rank = std::clamp(q, 0.0, 1.0) * last + 0.5;
  return values[static_cast<std::size_t>(rank)];
}

}  // namespace followd::core
