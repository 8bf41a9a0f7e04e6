// SPDX-License-Identifier: Apache-2.0
// Closed-loop short scenarios: the daemon's pipeline (tracker, loss judge,
// state machine, servo, limits, safety: app::GuiderStack with the shipped
// config/followd.toml) follows a simulated person through a rendered world
// and is scored against ground truth on what a robot builder cares about.
// Seeded and stepped, so every run with a seed is the same run.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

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

nlohmann::json run(const std::string& scenario, std::int64_t seed) {
  RunOptions o;
  o.seed = seed;
  const nlohmann::json m = run(scenario, o);
  EXPECT_EQ(m["seed"].get<std::int64_t>(), seed);
  return m;
}

// Every scenario test below runs once per seed: each seed is another draw of
// every noise source (each range sensor, the wheel slip, the camera shake;
// one stream per source), and a bound must hold on every draw. (Until
// session 11 they ran once, on one draw shared by all range sensors:
// crossing's 0.93 held on it and failed on two of five other seeds.)
// Bounds come from the runs over these seeds, less slack for one second of
// the scenario, and from what the scenario is for.
const auto kSeeds = ::testing::Values(std::int64_t{1}, std::int64_t{2}, std::int64_t{3});
std::string seed_name(const ::testing::TestParamInfo<std::int64_t>& info) {
  return "seed" + std::to_string(info.param);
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
  // The first passer-by's loss (8.34 s) and its recovery (8.64 s) in the
  // full run fall inside the 9 s: the window includes a re-detection search.
  EXPECT_EQ(a["lost_events"].get<int>(), 1);
  EXPECT_EQ(a["recovered_events"].get<int>(), 1);
  EXPECT_EQ(a["budget"].get<std::string>(), "cost model");
  for (const auto& [key, value] : a.items()) {
    if (key == "wall_seconds" || key == "cpu_seconds" || key == "speedup" || key == "time_split_s") continue;
    EXPECT_EQ(value, b[key]) << key;
  }
}

// Without a seed the noise streams are seeded from the scenario's seed (1 in
// crossing.toml): the same run as seed 1, one stream per source; another
// seed is another run.
TEST(NoiseSeed, unset_is_the_scenario_seed_and_another_seed_is_another_draw) {
  RunOptions o;
  o.until_s = 3.0;
  const nlohmann::json unset = run("crossing", o);
  o.seed = 1;
  const nlohmann::json one = run("crossing", o);
  o.seed = 2;
  const nlohmann::json two = run("crossing", o);
  EXPECT_EQ(unset["seed"], 1);
  EXPECT_EQ(unset["noise_streams"], "one per source");
  for (const char* key : {"distance_mean_m", "path_m", "box_height_ratio_median", "frames"})
    EXPECT_EQ(unset[key], one[key]) << key;
  for (const char* key : {"distance_mean_m", "path_m", "box_height_ratio_median"})
    EXPECT_NE(one[key], two[key]) << key;
}

std::vector<nlohmann::json> read_trace(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

// The trace records each range sensor's latest reading, read one sensor per
// fl-range period in turn as on the robot (three sensors: each reading
// replaced every 150 ms, not every 50 ms), and of each re-detection pass
// which tier of rule 3 held and the candidate the search turn keeps in view.
TEST(SimTrace, records_the_range_round_the_pass_tiers_and_the_candidate) {
  // One file per process: ctest runs of other checkouts share the temp dir.
  const std::filesystem::path path = std::filesystem::path(::testing::TempDir()) /
                                     ("followd_sim_trace_" + std::to_string(::getpid()) + ".jsonl");
  RunOptions o;
  o.until_s = 9.0;  // holds the first passer-by's loss and re-detection
  o.trace_path = path.string();
  (void)run("crossing", o);
  const std::vector<nlohmann::json> lines = read_trace(path);
  std::filesystem::remove(path);
  ASSERT_GT(lines.size(), 250U);
  int front_changes = 0, searches = 0, candidates = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const nlohmann::json& l = lines[i];
    ASSERT_EQ(l["ranges"].size(), 3U) << "frame " << i;
    ASSERT_TRUE(l.contains("candidate")) << "frame " << i;
    if (i > 0 && l["ranges"][0] != lines[i - 1]["ranges"][0]) ++front_changes;
    if (!l["candidate"].is_null()) {
      ++candidates;
      EXPECT_EQ(l["state"], "LOST");
      EXPECT_EQ(l["candidate"].size(), 2U);
    }
    if (!l.contains("search")) continue;
    ++searches;
    const nlohmann::json& p = l["search"];
    for (const char* key : {"colour_tier", "impostor_tier", "on_walk"})
      EXPECT_TRUE(p.contains(key) && p[key].is_boolean()) << key << " at frame " << i;
    EXPECT_TRUE(p.contains("person_check") && p["person_check"].is_number_integer()) << "frame " << i;
    EXPECT_TRUE(p.contains("context") && p["context"].is_number()) << "frame " << i;
    EXPECT_TRUE(p.contains("strip") && p["strip"].size() == 4U) << "frame " << i;
  }
  // The front sonar sees the target all along: a new reading at most every
  // 150 ms, 4.5 camera frames (every sensor each 50 ms changed it on 2 of 3).
  EXPECT_GT(front_changes, 0);
  EXPECT_LE(front_changes, static_cast<int>(lines.size()) / 4);
  // The passer-by's loss is searched, and a candidate waits for its
  // confirming passes before it is adopted (measured: on 3 frames).
  EXPECT_GE(searches, 3);
  EXPECT_GE(candidates, 1);
}

// `--start-at` begins a run late in a scenario: the robot stands on the
// target's path follow_distance_m (2 m) behind her, facing her, and follows
// from there. straight.toml: she waits 1 s at x = 2.5 m, then walks +x at
// 0.5 m/s, so at 11 s she is at 7.5 m and the robot starts at 5.5 m.
TEST(StartAt, begins_on_the_target_path_behind_her_and_follows_from_there) {
  const std::filesystem::path path = std::filesystem::path(::testing::TempDir()) /
                                     ("followd_sim_start_" + std::to_string(::getpid()) + ".jsonl");
  RunOptions o;
  o.start_s = 11.0;
  o.until_s = 15.0;
  o.trace_path = path.string();
  const nlohmann::json m = run("straight", o);
  const std::vector<nlohmann::json> lines = read_trace(path);
  std::filesystem::remove(path);
  EXPECT_DOUBLE_EQ(m["start_s"].get<double>(), 11.0);
  EXPECT_NEAR(m["sim_seconds"].get<double>(), 4.0, 0.011);
  EXPECT_NEAR(m["frames"].get<int>(), 120, 1);  // 30 Hz
  ASSERT_FALSE(lines.empty());
  const nlohmann::json& first = lines.front();
  EXPECT_NEAR(first["t_s"].get<double>(), 11.0, 0.05);
  EXPECT_NEAR(first["robot"]["x_m"].get<double>(), 5.5, 0.05);
  EXPECT_NEAR(first["robot"]["y_m"].get<double>(), 0.0, 0.01);
  EXPECT_NEAR(first["robot"]["yaw_deg"].get<double>(), 0.0, 0.5);
  EXPECT_NEAR(first["distance_m"].get<double>(), 2.0, 0.05);
  // It follows her from there: tracked all along, never lost.
  EXPECT_EQ(lines.back()["state"], "FOLLOW");
  EXPECT_EQ(m["lost_events"].get<int>(), 0);
  EXPECT_EQ(m["distractor_frames"].get<int>(), 0);
  EXPECT_GT(m["path_m"].get<double>(), 1.0);
}

TEST(StartAt, refuses_a_time_the_target_is_not_yet_2_m_along_or_outside_the_scenario) {
  const auto refusal = [](double start_s, double until_s = 0.0) {
    RunOptions o;
    o.start_s = start_s;
    o.until_s = until_s;
    try {
      (void)run("straight", o);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  // At 3 s she has walked 1 m of her path: no spot 2 m behind her on it.
  EXPECT_NE(refusal(3.0).find("has not yet walked 2.0 m"), std::string::npos) << refusal(3.0);
  EXPECT_NE(refusal(1000.0).find("outside scenario 'straight'"), std::string::npos) << refusal(1000.0);
  EXPECT_NE(refusal(11.0, 10.0).find("--until 10.0 is not after --start-at 11.0"), std::string::npos);
}

// Two passers-by walk between the robot and the target (crossing.toml).
class CrossingScenario : public ::testing::TestWithParam<std::int64_t> {};
TEST_P(CrossingScenario, passers_by_are_never_followed_and_never_hit) {
  const nlohmann::json m = run("crossing", GetParam());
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
  // recovered; seeds 1-3 (session 11): lost 2 recovered 2 each, within
  // 0.26-0.34 s.
  EXPECT_GE(m["lost_events"].get<int>(), 1);  // the crossing is hard enough to lose it
  EXPECT_EQ(m["recovered_events"].get<int>(), m["lost_events"].get<int>());
}
INSTANTIATE_TEST_SUITE_P(Seeds, CrossingScenario, kSeeds, seed_name);

// The band bound of the crossing (0.93: the 0.987 run less 1 s) held on one
// draw of the noise (0.969, session 10) and fails on every seed since the
// sonars are read as on the robot (session 11, seeds 1 / 2 / 3: 0.905 /
// 0.892 / 0.889; before, with every sensor each 50 ms, 0.786 / 0.759 / 0.932).
// Not re-detection (both losses recovered within 0.34 s on every seed):
// the robot stands (1) 2 s at a protective stop when a passer-by's echo
// comes inside the stop distance (seeds 2, 3: the second one, 16.57-18.6 s)
// and (2) short of the band after each crossing, the depth aid holding 2.0 m
// to the target's front surface (the sonar's echo, 0.22 m nearer than the
// person's centre the band is measured to). Both in the servo (notes
// s11/seeds11.md). Session 12 (band12): the depth aid adds
// servo.person_half_depth_m to the range and the stop is released
// guider.protective_resume_clear_s after the path is clear: 1.000 / 0.944 /
// 1.000, but with a stop distance short of the sonar's latency; with the
// reading's age and the median's lag counted (session 13): 0.899 / 0.938 /
// 0.934 (seed 1: stopped 8.74-9.84 s for the first passer-by, then the
// restart from rest, and after the 16.1 s loss the integral starts empty,
// v 0.37 -> 0 at 16.5-17.0 s). Disabled then, not lowered. Session 14
// (band14): the linear integral is held across a short loss
// (servo.integral_hold_s), the 17.64-18.30 s fall-out is gone: 0.933 /
// 0.938 / 0.934; with obstacle passing (avoid13, landed before it; 0.933 /
// 0.891 / 0.935 without the hold) 0.933 / 0.933 / 0.935. Seed 1's remaining
// loss is the restart from rest after the protective stop (out 9.94-11.20 s,
// the acceleration limit). Session 15 (echo15): the stop is released as soon
// as the path is clear when the echoes that blocked it were measured walking
// off (servo.moved_off_m), not 0.5 s later: with rules.relearn_weak_resume
// (seed 2 0.863 without it: the truer box drives faster into the second
// passer-by's stop) 1.000 / 1.000 / 1.000.
class CrossingBand : public ::testing::TestWithParam<std::int64_t> {};
TEST_P(CrossingBand, the_robot_stays_in_the_follow_band) {
  const nlohmann::json m = run("crossing", GetParam());
  EXPECT_GE(m["within_band"].get<double>(), 0.93);
}
INSTANTIATE_TEST_SUITE_P(Seeds, CrossingBand, kSeeds, seed_name);

// The target stops twice (4 s, 3 s) in front of the robot (stop_and_go.toml).
class StopAndGoScenario : public ::testing::TestWithParam<std::int64_t> {};
TEST_P(StopAndGoScenario, robot_keeps_the_distance_and_never_runs_into_the_target) {
  const nlohmann::json m = run("stop_and_go", GetParam());
  EXPECT_EQ(m["collisions"].get<int>(), 0);
  EXPECT_GE(m["min_clearance_people_m"].get<double>(), 1.0);
  EXPECT_EQ(m["distractor_frames"].get<int>(), 0);
  // Measured with the wide default lens (fy 450): within_band 0.681 (25 s),
  // never lost (fy 554 on main 7eb0a7c: 0.717); the tracker's box did not
  // shrink when the person walked away. Session 11, seeds 1 / 2 / 3 (the
  // sonars read as on the robot): 0.914 / 0.896 / 0.904, never lost.
  // Session 12 (the depth aid to the person's centre, band12): 0.988 /
  // 0.943 / 0.924. The bound is the lowest less 1 s (0.04) of slack.
  EXPECT_EQ(m["lost_events"].get<int>(), 0);
  EXPECT_GE(m["within_band"].get<double>(), 0.88);
}
INSTANTIATE_TEST_SUITE_P(Seeds, StopAndGoScenario, kSeeds, seed_name);

// A distractor dressed exactly like the target walks towards the robot and
// passes close beside the target (lookalike.toml).
class LookalikeScenario : public ::testing::TestWithParam<std::int64_t> {};
TEST_P(LookalikeScenario, a_stranger_in_the_same_clothes_is_never_followed) {
  const nlohmann::json m = run("lookalike", GetParam());
  EXPECT_EQ(m["distractor_frames"].get<int>(), 0);
  EXPECT_EQ(m["off_target_frames"].get<int>(), 0);
  EXPECT_EQ(m["lost_events"].get<int>(), 0);
  EXPECT_EQ(m["collisions"].get<int>(), 0);
  // Measured with the default lens (fy 450): within_band 0.993, box height /
  // true height median 1.01 (p05 0.97, p95 1.05); session 11, seeds 1-3:
  // 1.000 each. The bound is the lowest less 1.75 s (0.05) of slack.
  EXPECT_GE(m["within_band"].get<double>(), 0.95);
}
INSTANTIATE_TEST_SUITE_P(Seeds, LookalikeScenario, kSeeds, seed_name);

// The long walk's kiosk (long_walk.toml, lap 1): the robot ends beside the
// kiosk, she walks round it and is hidden from 287 s; the twin (her clothes,
// her height, walking the other way at 0.8 m/s) passes in front of the
// robot 3-7 m away while it searches, turning in place. With the default
// 8 s search the robot stops before the twin comes by; a longer one (20 s
// here, as a search that keeps her place in view longer would) must not
// adopt the twin. Measured on main 3627b22: adopted on the colour tier at
// 306.64 s, 41 distractor frames, FOLLOW at the end; with rules.walk_back_m
// (the twin stands behind her last place against her walk) 0, STOPPED.
TEST(KioskTwin, a_longer_search_does_not_adopt_the_twin_while_the_target_is_hidden) {
  app::Config cfg = app::load_config(kSource / "config/followd.toml");
  cfg.guider.search_timeout_s = 20.0;
  const Scenario s = load_scenario(kSource / "tools/sim/scenarios/long_walk.toml");
  RunOptions o;
  o.start_s = 275.0;
  o.until_s = 308.0;
  const nlohmann::json m = run_scenario(s, cfg, o).metrics;
  EXPECT_EQ(m["distractor_frames"].get<int>(), 0);
  EXPECT_EQ(m["collisions"].get<int>(), 0);
  // The stretch holds the kiosk's loss and the twin's pass.
  EXPECT_GE(m["lost_events"].get<int>(), 1);
}

// The target turns behind a building and walks away for good (gone.toml):
// the guider loses it, searches, gives up after guider.search_timeout_s (8 s)
// and the robot must be standing still at the end.
class GoneScenario : public ::testing::TestWithParam<std::int64_t> {};
TEST_P(GoneScenario, robot_stops_when_the_target_is_gone) {
  const nlohmann::json m = run("gone", GetParam());
  EXPECT_GE(m["lost_events"].get<int>(), 1);
  EXPECT_EQ(m["final_state"].get<std::string>(), "STOPPED");
  EXPECT_LT(std::abs(m["final_speed_m_s"].get<double>()), 0.02);
  EXPECT_LT(std::abs(m["final_turn_rad_s"].get<double>()), 0.05);
  EXPECT_GE(m["at_rest_for_s"].get<double>(), 2.0);
  EXPECT_EQ(m["collisions"].get<int>(), 0);
}
INSTANTIATE_TEST_SUITE_P(Seeds, GoneScenario, kSeeds, seed_name);

}  // namespace
}  // namespace followd::sim
