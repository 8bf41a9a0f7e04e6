// SPDX-License-Identifier: Apache-2.0
// Closed-loop short scenarios: the daemon's pipeline (tracker, loss judge,
// state machine, servo, limits, safety: app::GuiderStack with the shipped
// config/followd.toml) follows a simulated person through a rendered world
// and is scored against ground truth on what a robot builder cares about.
// Seeded and stepped, so every run is the same run.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "app/config.hpp"
#include "sim/runner.hpp"
#include "sim/scenario.hpp"

namespace followd::sim {
namespace {

const std::filesystem::path kSource(FOLLOWD_SOURCE_DIR);

nlohmann::json run(const std::string& scenario, const RunOptions& options = {}) {
  const app::Config cfg = app::load_config(kSource / "config/followd.toml");
  const Scenario s = load_scenario(kSource / "tools/sim/scenarios" / (scenario + ".toml"));
  return run_scenario(s, cfg, options).metrics;
}

// `--until` stops the scenario at that simulated time with the metrics of
// the run so far; with the default (cost-model) re-detection budget two runs
// make the same decisions, so every metric but the wall and CPU times is
// the same.
TEST(RunUntil, stops_at_the_given_time_and_two_runs_agree) {
  RunOptions o;
  o.until_s = 9.0;
  const nlohmann::json a = run("crossing", o);
  const nlohmann::json b = run("crossing", o);
  // The loop stops on the first servo step (10 ms) at or after 9 s; the
  // scenario itself lasts 19 s.
  EXPECT_NEAR(a["sim_seconds"].get<double>(), 9.0, 0.011);
  EXPECT_GT(a["scenario_seconds"].get<double>(), 18.0);
  // 30 Hz camera (config/followd.toml): 9 s hold 270 frames.
  EXPECT_NEAR(a["frames"].get<int>(), 270, 1);
  // The first passer-by's loss (8.34 s) and its recovery (8.67 s) in the
  // full run fall inside the 9 s: the window includes a re-detection search.
  EXPECT_EQ(a["lost_events"].get<int>(), 1);
  EXPECT_EQ(a["recovered_events"].get<int>(), 1);
  EXPECT_EQ(a["budget"].get<std::string>(), "cost model");
  for (const auto& [key, value] : a.items()) {
    if (key == "wall_seconds" || key == "cpu_seconds" || key == "speedup" || key == "time_split_s") continue;
    EXPECT_EQ(value, b[key]) << key;
  }
}

// Two passers-by walk between the robot and the target (crossing.toml).
TEST(CrossingScenario, passers_by_are_never_followed_and_never_hit) {
  const nlohmann::json m = run("crossing");
  // The scenario does what it claims: a passer-by hid most of the target.
  EXPECT_LT(m["min_target_visibility"].get<double>(), 0.5);
  EXPECT_EQ(m["distractor_frames"].get<int>(), 0);
  EXPECT_EQ(m["collisions"].get<int>(), 0);
  EXPECT_GE(m["min_clearance_people_m"].get<double>(), 0.3);
  EXPECT_GE(m["min_clearance_obstacles_m"].get<double>(), 0.3);
  // Each passer-by hides the target (visibility 0) for a moment and the
  // guider calls it lost. With the 60 degree lens (fy 554, before the wide
  // default) the re-detector found it again both times: within_band 0.987 on
  // main 7eb0a7c, 0.932 on 8f20563, lost 2 recovered 2. With the default
  // wide lens (fy 450) it is lost at 8.34 s and never found again, searched
  // the wrong way (left) and STOPPED on 28ef9be (0.499, lost 1, recovered
  // 0); with the re-detection of main 5c9e0b0 both losses are recovered
  // again: within_band 0.987, lost 2, recovered 2. Every loss must be
  // recovered; the band bound is that run less 1 s (0.05).
  EXPECT_GE(m["lost_events"].get<int>(), 1);  // the crossing is hard enough to lose it
  EXPECT_EQ(m["recovered_events"].get<int>(), m["lost_events"].get<int>());
  EXPECT_GE(m["within_band"].get<double>(), 0.93);
}

// The target stops twice (4 s, 3 s) in front of the robot (stop_and_go.toml).
TEST(StopAndGoScenario, robot_keeps_the_distance_and_never_runs_into_the_target) {
  const nlohmann::json m = run("stop_and_go");
  EXPECT_EQ(m["collisions"].get<int>(), 0);
  EXPECT_GE(m["min_clearance_people_m"].get<double>(), 1.0);
  EXPECT_EQ(m["distractor_frames"].get<int>(), 0);
  // Measured with the wide default lens (fy 450): within_band 0.681 (25 s),
  // never lost (fy 554 on main 7eb0a7c: 0.717). In the band while the target
  // walks and during the stops; out of it (up to 3.1 m) after each restart:
  // the tracker's box does not shrink when the person walks away (box height
  // / true height 0.98 during the first stop, 1.3 from 15 s on; the JSON's
  // box_height_ratio_median 1.28, p95 1.36), so the servo believes the target
  // nearer than it is. The bound (0.67) is kept from the fy 554 run.
  EXPECT_GE(m["within_band"].get<double>(), 0.67);
}

// A distractor dressed exactly like the target walks towards the robot and
// passes close beside the target (lookalike.toml).
TEST(LookalikeScenario, a_stranger_in_the_same_clothes_is_never_followed) {
  const nlohmann::json m = run("lookalike");
  EXPECT_EQ(m["distractor_frames"].get<int>(), 0);
  EXPECT_EQ(m["off_target_frames"].get<int>(), 0);
  EXPECT_EQ(m["lost_events"].get<int>(), 0);
  EXPECT_EQ(m["collisions"].get<int>(), 0);
  // Measured with the default lens (fy 450): within_band 0.993, box height /
  // true height median 1.01 (p05 0.97, p95 1.05). The bound is that run less
  // 1.75 s (0.05) of slack.
  EXPECT_GE(m["within_band"].get<double>(), 0.94);
}

// The target turns behind a building and walks away for good (gone.toml):
// the guider loses it, searches, gives up after guider.search_timeout_s (8 s)
// and the robot must be standing still at the end.
TEST(GoneScenario, robot_stops_when_the_target_is_gone) {
  const nlohmann::json m = run("gone");
  EXPECT_GE(m["lost_events"].get<int>(), 1);
  EXPECT_EQ(m["final_state"].get<std::string>(), "STOPPED");
  EXPECT_LT(std::abs(m["final_speed_m_s"].get<double>()), 0.02);
  EXPECT_LT(std::abs(m["final_turn_rad_s"].get<double>()), 0.05);
  EXPECT_GE(m["at_rest_for_s"].get<double>(), 2.0);
  EXPECT_EQ(m["collisions"].get<int>(), 0);
}

}  // namespace
}  // namespace followd::sim
