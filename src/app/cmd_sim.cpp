// SPDX-License-Identifier: Apache-2.0
// `followd sim`: the closed-loop simulator (tools/sim). Renders the robot's
// camera view of a scenario, runs the daemon's pipeline (the same guider as
// `followd run`) against it through simulated camera, drive and ultrasonic
// devices, and reports metrics.
#include <filesystem>
#include <fstream>
#include <iostream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "app/commands.hpp"
#include "sim/runner.hpp"

#ifndef FOLLOWD_SCENARIO_DIR
#define FOLLOWD_SCENARIO_DIR "tools/sim/scenarios"
#endif

namespace followd::app {
namespace {

struct SimOptions {
  std::string scenario = "quick";
  std::string json_path;
  std::string plot_path;
  std::string video_path;
  std::string trace_path;
  std::string figures;  ///< empty: the scenario's
  double speed = 0.0;
  double until_s = 0.0;
  double start_s = 0.0;
  bool wall_budget = false;
  bool quiet = false;
  bool serial = false;
  std::int64_t seed = -1;  ///< -1: the scenario's seed
  int seeds = 1;           ///< runs with seed, seed + 1, ...
};

std::filesystem::path resolve_scenario(const std::string& name) {
  if (std::filesystem::exists(name)) return name;
  for (const std::filesystem::path& dir :
       {std::filesystem::path(FOLLOWD_SCENARIO_DIR), std::filesystem::path("tools/sim/scenarios")}) {
    const auto p = dir / (name + ".toml");
    if (std::filesystem::exists(p)) return p;
  }
  throw std::runtime_error(
      fmt::format("no scenario '{}' (looked for {}/{}.toml)", name, FOLLOWD_SCENARIO_DIR, name));
}

std::string summary_line(const sim::Scenario& scenario, const Config& config, const nlohmann::json& m) {
  return fmt::format(
      "sim {} (seed {}): {:.0f} s simulated in {:.1f} s wall ({:.1f}x); within {:.1f}+-{:.1f} m {:.1f} % of "
      "the time; distance mean {:.2f} m, p95 {:.2f} m; collisions {}; distractor frames {}; lost {} "
      "recovered {}; path {:.1f} m; final state {}; budget {}",
      scenario.name, m["seed"].dump(), m["sim_seconds"].get<double>(), m["wall_seconds"].get<double>(),
      m["speedup"].get<double>(), config.servo.follow_distance_m, config.servo.follow_band_m,
      100.0 * m["within_band"].get<double>(), m["distance_mean_m"].get<double>(),
      m["distance_p95_m"].get<double>(), m["collisions"].get<int>(), m["distractor_frames"].get<int>(),
      m["lost_events"].get<int>(), m["recovered_events"].get<int>(), m["path_m"].get<double>(),
      m["final_state"].get<std::string>(), m["budget"].get<std::string>());
}

void write_json(const std::string& path, const std::string& text) {
  if (path.empty()) return;
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << text << '\n';
}

/// `--seeds N`: the scenario once per seed, a line each and the spread of
/// within_band (one run's figure moves with the noise realisation).
nlohmann::json seeds_report(const sim::Scenario& scenario, const std::vector<nlohmann::json>& runs) {
  nlohmann::json seeds = nlohmann::json::array();
  double sum = 0.0, lo = 1.0, hi = 0.0;
  int collisions = 0, distractors = 0;
  for (const nlohmann::json& m : runs) {
    const double w = m["within_band"].get<double>();
    seeds.push_back(m["seed"]);
    sum += w;
    lo = std::min(lo, w);
    hi = std::max(hi, w);
    collisions += m["collisions"].get<int>();
    distractors += m["distractor_frames"].get<int>();
  }
  const double mean = sum / static_cast<double>(runs.size());
  std::cout << fmt::format(
      "sim {} over {} seeds: within_band mean {:.1f} %, min {:.1f} %, max {:.1f} %; "
      "collisions {}, distractor frames {} in all\n",
      scenario.name, runs.size(), 100.0 * mean, 100.0 * lo, 100.0 * hi, collisions, distractors);
  return {{"scenario", scenario.name},
          {"seeds", seeds},
          {"within_band", {{"mean", mean}, {"min", lo}, {"max", hi}}},
          {"collisions", collisions},
          {"distractor_frames", distractors},
          {"runs", runs}};
}

int run_sim(const GlobalOptions& g, const SimOptions& o) {
  const Config config = load_effective_config(g);
  sim::Scenario scenario = sim::load_scenario(resolve_scenario(o.scenario));
  if (!o.figures.empty()) scenario.figures = o.figures;
  if (o.seeds > 1 && (!o.plot_path.empty() || !o.video_path.empty() || !o.trace_path.empty()))
    throw std::runtime_error("--seeds: --plot, --video and --trace write one run; give --seed N instead");
  sim::RunOptions run;
  run.speed = o.speed;
  run.pipelined = !o.serial;
  run.until_s = o.until_s;
  run.start_s = o.start_s;
  run.wall_clock_budget = o.wall_budget;
  run.video_path = o.video_path;
  run.plot_path = o.plot_path;
  run.trace_path = o.trace_path;
  if (!o.quiet) run.progress = [](const std::string& line) { spdlog::info("sim: {}", line); };
  // One noise stream per source, seeded from --seed (default: the scenario's seed).
  const std::int64_t first_seed = o.seed >= 0 ? o.seed : scenario.seed;
  spdlog::info("sim: scenario '{}' ({})", scenario.name, scenario.description);
  spdlog::info("sim: re-detection budget: {}; people drawn as {}; noise {}, one stream per source",
               sim::budget_mode(run), scenario.figures,
               o.seeds == 1 ? fmt::format("seed {}", first_seed)
                            : fmt::format("seeds {} .. {}", first_seed, first_seed + o.seeds - 1));
  if (o.start_s > 0.0)
    spdlog::info("sim: starting at {:.1f} s, the robot on the target's path {:.1f} m behind her", o.start_s,
                 config.servo.follow_distance_m);
  if (o.until_s > 0.0) spdlog::info("sim: stopping at {:.1f} s simulated", o.until_s);
  std::vector<nlohmann::json> runs;
  for (int k = 0; k < o.seeds; ++k) {
    run.seed = first_seed + k;
    runs.push_back(sim::run_scenario(scenario, config, run).metrics);
    if (o.seeds == 1) std::cout << runs.back().dump(2) << '\n';
    std::cout << summary_line(scenario, config, runs.back()) << '\n' << std::flush;
  }
  write_json(o.json_path, o.seeds == 1 ? runs.front().dump(2) : seeds_report(scenario, runs).dump(2));
  return 0;
}

}  // namespace

void add_sim_command(CLI::App& app, const GlobalOptions& g, CommandRunner& run) {
  auto opts = std::make_shared<SimOptions>();
  CLI::App* sub = app.add_subcommand("sim", "run the closed-loop simulator on a scenario");
  sub->add_option("--scenario", opts->scenario,
                  "scenario name (tools/sim/scenarios/NAME.toml) or a file path")
      ->capture_default_str();
  sub->add_option("--json", opts->json_path, "write the metrics JSON to this file");
  sub->add_option("--plot", opts->plot_path, "write a top-down trajectory plot (PNG)");
  sub->add_option("--video", opts->video_path, "write the camera video with overlays (MP4)");
  sub->add_option("--trace", opts->trace_path,
                  "write one JSON line per frame (state, guider box, true box, distance, command)");
  sub->add_option("--speed", opts->speed, "0: as fast as possible, 1: real time, x: x times real time")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--until", opts->until_s,
                  "stop at this simulated time (s) and report the metrics of the run so far (0: the end)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--start-at", opts->start_s,
                  "begin at this scenario time (s): the robot on the target's own path follow_distance_m "
                  "behind her, facing her, the follow started on her box then (0: the scenario's start); "
                  "a late stretch of a long walk without the walk before it")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--wall-budget", opts->wall_budget,
                "plan re-detection passes by the wall clock as the daemon does (default: a fixed cost "
                "model, so the run does not depend on the machine's load)");
  sub->add_option("--figures", opts->figures,
                  "draw people as 'blocks' or 'human' figures (default: the scenario's figures key)")
      ->check(CLI::IsMember({"blocks", "human"}));
  sub->add_option("--seed", opts->seed,
                  "seed of the noise streams, one per source (each range sensor, replacing range.sim_seed; "
                  "wheel slip; camera shake); default: the scenario's seed. The world's looks always come "
                  "from the scenario's seed")
      ->check(CLI::Range(0, 2'147'483'647));
  sub->add_option(
         "--seeds", opts->seeds,
         "run the scenario with this many seeds (--seed, default the scenario's seed, then + 1, ...), "
         "a line each and the mean / min / max of within_band; --json then holds every run")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  sub->add_flag("--quiet", opts->quiet, "no progress lines");
  sub->add_flag("--serial", opts->serial,
                "one thread, zero capture-to-servo latency (default: vision on a second thread, "
                "each measurement acts one camera period after capture)");
  sub->callback([&g, &run, opts] { run = [&g, opts] { return run_sim(g, *opts); }; });
}

}  // namespace followd::app
