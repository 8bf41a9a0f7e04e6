// SPDX-License-Identifier: Apache-2.0
#include <cstdio>

#include <fmt/format.h>

#include "eval.hpp"
#include "report.hpp"
#include "sequence.hpp"
#include "track/factory.hpp"

namespace followd::eval {

int run_one_pass_eval(const EvalOptions& opt) {
  Results results;
  results.tracker_order = opt.trackers;
  for (const auto& name : opt.trackers) results.trackers[name] = TrackerResults{};
  bool outputs_ok = true;
  for (const auto& dir : opt.sequence_dirs) {
    std::string error;
    // One sequence in memory at a time; decoding happens before any timing.
    const auto seq = load_sequence(dir, error);
    if (!seq) {
      fmt::print(stderr, "skipping {}: {}\n", dir, error);
      continue;
    }
    results.sequence_order.push_back(seq->name);
    for (const auto& name : opt.trackers) {
      auto tracker = track::make_tracker(name, opt.params);
      const RunRecord rec = run_one_pass(*tracker, *seq);
      if (!rec.init_ok) fmt::print(stderr, "{} on {}: init refused the first box\n", name, seq->name);
      auto& t = results.trackers[name];
      t.sequences[seq->name] = rec.scores(seq->truth);
      t.curves[seq->name] = curves(rec.boxes(), seq->truth);
      const Scores& s = t.sequences[seq->name];
      fmt::print(stderr, "{:>18} {:>20}: prec20 {:.3f} auc {:.3f} scale25 {:.3f} fps {:.0f}\n", seq->name,
                 name, s.prec20, s.auc, s.scale25, s.fps);
      if (!opt.boxes_dir.empty() && !write_boxes(opt.boxes_dir, name, seq->name, rec)) {
        fmt::print(stderr, "cannot write boxes under {}\n", opt.boxes_dir);
        outputs_ok = false;
      }
    }
  }
  if (results.sequence_order.empty()) {
    fmt::print(stderr, "nothing could be evaluated\n");
    return 1;
  }
  fmt::print("{}", markdown_table(results));
  if (!opt.json_path.empty() && !write_json(results, opt.json_path)) {
    fmt::print(stderr, "cannot write {}\n", opt.json_path);
    outputs_ok = false;
  }
  if (!opt.plots_dir.empty() && !write_plots(results, opt.plots_dir)) {
    fmt::print(stderr, "cannot write plots in {}\n", opt.plots_dir);
    outputs_ok = false;
  }
  return outputs_ok ? 0 : 2;
}

}  // namespace followd::eval
