// SPDX-License-Identifier: Apache-2.0
#include "redetect/fixed_cost_model.hpp"

#include <fmt/format.h>

namespace followd::redetect {

double FixedCostModel::probe_ms() const {
  // A probe evaluates the frozen filter: its cost grows with its grid.
  return 1e-3 * kProbeUsPerCell * appearance_.frozen_grid_cells();
}

double FixedCostModel::detect_ms(const SearchRegion& region) const {
  return 1e-6 * kHogNsPerPixelLevel * detector_.work(region);
}

std::string FixedCostModel::describe() {
  return fmt::format(
      "cost model, deterministic ({} us per probe and grid cell, {} ns per HOG pixel and level)",
      kProbeUsPerCell, kHogNsPerPixelLevel);
}

}  // namespace followd::redetect
