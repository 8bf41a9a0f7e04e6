// SPDX-License-Identifier: Apache-2.0
#pragma once
// The closed loop: the daemon's own pipeline (app::GuiderStack, the same
// construction as `followd run` and `replay`) in stepped mode on a
// hal::sim::SteppedClock, over the simulator's devices: WorldCamera (renders
// the robot's view at the camera rate), PlantDrive (moves the plant) and
// hal::sim::SimRangeSensor over ray-cast ultrasonic truth. Each
// Pipeline::step() advances the clock one servo period; the devices integrate
// the plant to the clock before every grab, ping, feedback and command. The
// runner records ground truth against what the guider believed.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/config.hpp"
#include "sim/devices.hpp"

namespace followd::sim {

struct RunOptions {
  double speed = 0.0;  ///< 0: as fast as possible; 1: real time; x: x times real time
  /// Vision on a second thread while the next frame renders: each
  /// measurement reaches the servo one camera period after capture (see
  /// app::Pipeline::set_pipelined_vision). false: zero latency, one thread.
  bool pipelined = true;
  /// Stop at this simulated time (s) and report the run so far (0: the
  /// scenario's end; a later time than the end is the end).
  double until_s = 0.0;
  /// Begin the run at this scenario time (s) instead of 0: the robot stands
  /// on the target's own path, follow_distance_m behind her, facing her, and
  /// the follow starts on her box then, so a late stretch of a long walk can
  /// be run without the whole walk before it. 0: the scenario's start pose.
  double start_s = 0.0;
  /// false: re-detection passes are charged by redetect::FixedCostModel, so
  /// a run's decisions do not depend on the machine's load (reproducible
  /// metrics); true: by the wall clock, as the daemon plans them.
  bool wall_clock_budget = false;
  std::string video_path;  ///< camera video with overlays (empty: none)
  std::string plot_path;   ///< top-down PNG of the trajectories (empty: none)
  /// One JSON line per frame: time, state, the guider's box, the target's
  /// true box, true distance, the commanded twist (empty: none).
  std::string trace_path;
  /// Every noise source draws from a stream of its own seeded from this
  /// (hal::sim::noise_stream: each range sensor, replacing range.sim_seed,
  /// the wheel slip, the camera shake); unset: the scenario's seed. Runs
  /// over several seeds show the spread of a figure (the short-scenario
  /// tests are bounded over seeds). The world (textures, people) always
  /// comes from the scenario.
  std::optional<std::int64_t> seed;
  /// Called about once per simulated 10 s with a one-line progress text.
  std::function<void(const std::string&)> progress;
};

struct Trajectories {
  std::vector<Vec2> robot, target;
  std::vector<std::vector<Vec2>> others;  ///< distractors
  std::vector<Vec2> lost_at;              ///< robot position at each lost event
};

struct RunResult {
  nlohmann::json metrics;  ///< see README "Simulator" for every key
  Trajectories paths;
};

/// The budget mode of `options` in words (printed by `followd sim`).
[[nodiscard]] std::string budget_mode(const RunOptions& options);

/// Runs `scenario` to its end (or options.until_s) with the guider built from `config` (camera
/// intrinsics and mounting, robot geometry, range sensors, the servo's
/// follow band for the metrics: all from the same configuration).
[[nodiscard]] RunResult run_scenario(const Scenario& scenario, const app::Config& config,
                                     const RunOptions& options);

/// Draws the top-down plot of a run.
void write_plot(const std::string& path, const World& world, const Trajectories& paths);

}  // namespace followd::sim
