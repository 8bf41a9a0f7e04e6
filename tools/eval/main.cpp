// SPDX-License-Identifier: Apache-2.0
// followd-eval: races trackers on OTB-layout sequences.
//   followd-eval [--trackers a,b,...] [--json F] [--plots D] [--boxes D] SEQDIR...
#include <algorithm>
#include <cstdio>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include "app/config.hpp"
#include "eval.hpp"
#include "long_term.hpp"
#include "track/factory.hpp"

int main(int argc, char** argv) {
  using namespace followd;
  CLI::App cli{"Race trackers on OTB-layout sequences (one-pass evaluation)"};
  eval::EvalOptions opt;
  std::string trackers = "followd,followd-notcb,opencv-kcf0,opencv-csrt";
  std::string config_path;
  std::vector<std::string> overrides;
  cli.add_option("--trackers", trackers, "comma-separated tracker names")->capture_default_str();
  cli.add_option("--json", opt.json_path, "write scores as JSON");
  cli.add_option("--plots", opt.plots_dir, "write OTB precision/success plots (PNG) here");
  cli.add_option("--boxes", opt.boxes_dir, "write per-frame boxes here");
  cli.add_option("--config", config_path, "followd.toml whose [tracker] table is used");
  cli.add_option("--set", overrides, "tracker parameter KEY=VALUE (TOML syntax) over the defaults")
      ->allow_extra_args(false);
  cli.add_option("sequences", opt.sequence_dirs, "sequence folders")->required();
  bool long_term = false;
  eval::LongTermOptions lt;
  cli.add_flag("--long-term", long_term,
               "out-of-view events with a virtual camera, re-detection metrics (long_term.hpp)");
  cli.add_option("--seed", lt.seed, "--long-term: seed of the events")->capture_default_str();
  cli.add_option("--absent-frames", lt.absent_frames, "--long-term: K, frames fully out of view")
      ->capture_default_str();
  cli.add_flag("--wall-budget", lt.wall_clock_budget,
               "--long-term: charge the re-detector's budget by the wall clock (as the daemon does; "
               "load-dependent) instead of the deterministic cost model");
  CLI11_PARSE(cli, argc, argv);

  if (!config_path.empty()) {
    try {
      const auto config = app::load_config(config_path);
      opt.params = config.tracker;
      lt.redetect = config.redetect;
    } catch (const std::exception& e) {
      fmt::print(stderr, "{}\n", e.what());
      return 2;
    }
  }
  if (!overrides.empty() && !config_path.empty()) {
    fmt::print(stderr, "--set applies to the defaults; put the keys in --config's file instead\n");
    return 2;
  }
  if (!overrides.empty()) {
    std::string text = "[tracker]\n";
    for (const auto& o : overrides) text += o + "\n";
    try {
      // Validated by the same describe() as the daemon's config.
      opt.params = app::parse_config(text, "--set").tracker;
    } catch (const app::ConfigError& e) {
      for (const auto& p : e.problems()) fmt::print(stderr, "{}\n", p);
      return 2;
    } catch (const std::exception& e) {
      fmt::print(stderr, "{}\n", e.what());
      return 2;
    }
  }
  if (long_term && cli.get_option("--trackers")->count() == 0) trackers = eval::kLongTermTrackers;
  const auto known = track::tracker_names();
  std::size_t start = 0;
  while (start <= trackers.size()) {
    const std::size_t comma = std::min(trackers.find(',', start), trackers.size());
    const std::string name = trackers.substr(start, comma - start);
    if (!name.empty()) {
      if (std::find(known.begin(), known.end(), name) == known.end()) {
        fmt::print(stderr, "unknown tracker '{}'; known: {}\n", name, fmt::join(known, ", "));
        return 2;
      }
      opt.trackers.push_back(name);
    }
    start = comma + 1;
  }
  cv::setNumThreads(1);  // every tracker single-threaded: fair FPS ratios
  return long_term ? eval::run_long_term_eval(opt, lt) : eval::run_one_pass_eval(opt);
}
