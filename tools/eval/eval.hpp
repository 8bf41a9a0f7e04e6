// SPDX-License-Identifier: Apache-2.0
#pragma once
// followd-eval's modes share these options; main.cpp parses them and calls
// one mode function (one-pass now; a long-term mode can be added alongside).
#include <string>
#include <vector>

#include "track/params.hpp"

namespace followd::eval {

struct EvalOptions {
  std::vector<std::string> trackers;
  std::vector<std::string> sequence_dirs;
  std::string json_path;  ///< empty: no JSON
  std::string plots_dir;  ///< empty: no plots
  std::string boxes_dir;  ///< empty: no per-frame boxes
  track::TrackerParams params;
};

/// OTB one-pass evaluation of every tracker on every sequence. Prints the
/// table; returns the process exit code (non-zero only when nothing could be
/// evaluated or an output could not be written).
[[nodiscard]] int run_one_pass_eval(const EvalOptions& opt);

}  // namespace followd::eval
