// SPDX-License-Identifier: Apache-2.0
#pragma once
// The reproducible re-detection budget: a pass is charged a fixed cost per
// probe (per cell of the memorised filter's grid) and per HOG call (per
// pixel of the resized region and pyramid level) instead of its wall time,
// so what a pass does does not depend on the machine's load. Used by
// `followd-eval --long-term` and `followd sim` (both: `--wall-budget` gives
// the daemon's clock back); the daemon itself plans with measured times.
//
//   redetect::FixedCostModel costs(hog, appearance);
//   redetector.set_cost_model(&costs);
#include <string>

#include "redetect/detector.hpp"
#include "redetect/kcf_appearance.hpp"
#include "redetect/redetector.hpp"

namespace followd::redetect {

class FixedCostModel final : public PassCostModel {
 public:
  /// This machine's unloaded times (measured 2026-12-12 on the eval
  /// sequences: 0.7-0.77 us per grid cell and probe, 100-140 ns per resized
  /// pixel over the 11 pyramid levels).
  static constexpr double kProbeUsPerCell = 0.8;
  static constexpr double kHogNsPerPixelLevel = 24.0;

  /// Borrows both; they must outlive the model.
  FixedCostModel(const HogPeopleDetector& detector, const KcfAppearance& appearance)
      : detector_(detector), appearance_(appearance) {}

  [[nodiscard]] double probe_ms() const override;
  [[nodiscard]] double detect_ms(const SearchRegion& region) const override;
  /// One line naming the mode and its constants (tools print it).
  [[nodiscard]] static std::string describe();

 private:
  const HogPeopleDetector& detector_;
  const KcfAppearance& appearance_;
};

}  // namespace followd::redetect
