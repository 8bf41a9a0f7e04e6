// SPDX-License-Identifier: Apache-2.0
#pragma once
// One-pass evaluation (OTB OPE): init on frame 1 with its ground truth, then
// update through every frame without re-initialisation.
#include <vector>

#include "core/geometry.hpp"
#include "metrics.hpp"
#include "sequence.hpp"
#include "track/tracker.hpp"

namespace followd::eval {

struct RunRecord {
  std::vector<track::TrackResult> results;  ///< one per frame, frame 1 = the init box
  double update_seconds = 0.0;              ///< wall time inside update() only
  bool init_ok = false;
  [[nodiscard]] std::vector<core::Box> boxes() const;
  [[nodiscard]] Scores scores(const std::vector<core::Box>& truth) const;
};

[[nodiscard]] RunRecord run_one_pass(track::Tracker& tracker, const Sequence& seq);

}  // namespace followd::eval
