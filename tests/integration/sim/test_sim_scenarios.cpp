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

nlohmann::json run(const std::string& scenario) {
  const app::Config cfg = app::load_config(kSource / "config/followd.toml");
  const Scenario s = load_scenario(kSource / "tools/sim/scenarios" / (scenario + ".toml"));
  return run_scenario(s, cfg, RunOptions{}).metrics;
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
  // Measured on main 7eb0a7c (loss rule: peak AND PSR weak; re-detection):
  // within_band 0.987, lost 2, recovered 2. Each passer-by hides the target
  // (visibility 0) for a moment, the guider calls it lost, the re-detector
  // finds it again when the passer-by has gone, and the robot stays in the
  // band. Every loss must be recovered; the band bound is that run less 1 s
  // (0.05) of slack for harmless timing changes. (Before the loss fix:
  // 0.491, lost for good at 8.5 s, STOPPED at 16.5 s.)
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
  // Measured on main 7eb0a7c: within_band 0.717 (25 s), never lost. In the
  // band while the target walks and during the stops; out of it (up to 3.2
  // m) after each restart, because the tracker's box has grown to about
  // 1.2-1.4x the person since the robot came closer than 2.08 m (the feet
  // leave the image: camera level at 0.9 m, fy 554), so the servo believes
  // the target nearer than it is. The bound is that run less 1 s (0.04) of
  // slack. (e941670: 0.556.)
  EXPECT_GE(m["within_band"].get<double>(), 0.67);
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
