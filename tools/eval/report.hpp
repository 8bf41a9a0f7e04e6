// SPDX-License-Identifier: Apache-2.0
#pragma once
// Results of an evaluation run and their outputs: markdown table, JSON,
// OTB precision/success plots, per-frame boxes.
#include <map>
#include <string>
#include <vector>

#include "metrics.hpp"
#include "one_pass.hpp"

namespace followd::eval {

struct TrackerResults {
  std::map<std::string, Scores> sequences;  ///< by sequence name
  std::map<std::string, Curves> curves;
  [[nodiscard]] Scores mean() const;
};

struct Results {
  std::vector<std::string> tracker_order;
  std::vector<std::string> sequence_order;
  std::map<std::string, TrackerResults> trackers;
};

[[nodiscard]] std::string markdown_table(const Results& r);
/// {"trackers": {NAME: {"mean": {...}, "sequences": {SEQ: {...}}}}}
[[nodiscard]] bool write_json(const Results& r, const std::string& path);
/// DIR/precision.png and DIR/success.png (mean over sequences).
[[nodiscard]] bool write_plots(const Results& r, const std::string& dir);
/// DIR/<tracker>/<sequence>.txt, one line per frame: x,y,w,h (1-based, as the
/// ground truth), peak, psr, lost.
[[nodiscard]] bool write_boxes(const std::string& dir, const std::string& tracker,
                               const std::string& sequence, const RunRecord& rec);

}  // namespace followd::eval
