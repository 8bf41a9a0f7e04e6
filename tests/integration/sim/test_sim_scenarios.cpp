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
  // Measured on main at e941670 + this change: within_band 0.491. The robot
  // starts in the band (target 2.5 m ahead) and stays in it until the first
  // passer-by hides the target at 8.4 s; the loss judge then (rightly) calls
  // the target lost, and with no re-acquirer wired into the guider yet the
  // search cannot find it again, so the robot stops at 16.5 s while the
  // target walks on: 9.3 s of 19 s in the band. The bound is that run less
  // 1 s (0.05) of slack for harmless timing changes; a guider that
  // re-acquires the target after the crossing will score far higher.
  EXPECT_GE(m["within_band"].get<double>(), 0.44);
}

// The target stops twice (4 s, 3 s) in front of the robot (stop_and_go.toml).
TEST(StopAndGoScenario, robot_keeps_the_distance_and_never_runs_into_the_target) {
  const nlohmann::json m = run("stop_and_go");
  EXPECT_EQ(m["collisions"].get<int>(), 0);
  EXPECT_GE(m["min_clearance_people_m"].get<double>(), 1.0);
  EXPECT_EQ(m["distractor_frames"].get<int>(), 0);
  // Measured on main at e941670 + this change: within_band 0.556 (25 s).
  // In the band while the target walks and during the first stop; out of it
  // (2.5-3.3 m) after each restart, because the tracker's box has grown to
  // about 1.4x the person since the robot came closer than 2 m (the box ran
  // past the image bottom), so the servo believes the target nearer than it
  // is. The bound is that run less 1 s (0.04) of slack.
  EXPECT_GE(m["within_band"].get<double>(), 0.51);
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
