// SPDX-License-Identifier: Apache-2.0
#include "redetect/fixed_cost_model.hpp"

#include <cmath>

#include <fmt/format.h>

namespace followd::redetect {

double FixedCostModel::probe_ms() const {
  // A probe evaluates the frozen filter: its cost grows with its grid.
  return 1e-3 * kProbeUsPerCell * appearance_.frozen_grid_cells();
}

double FixedCostModel::detect_ms(const SearchRegion& region) const {
  const auto plan = detector_.plan(region);
  // Level l of the pyramid holds 1 / scale_step^(2 l) of the pixels.
  double levels = 0.0;
  for (int l = 0; l < plan.levels; ++l) levels += std::pow(scale_step_, -2.0 * l);
  return 1e-6 * kHogNsPerPixelLevel * region.roi.area() * plan.resize * plan.resize * levels;
}

std::string FixedCostModel::describe() {
  return fmt::format(
      "cost model, deterministic ({} us per probe and grid cell, {} ns per HOG pixel and level)",
      kProbeUsPerCell, kHogNsPerPixelLevel);
}

}  // namespace followd::redetect
