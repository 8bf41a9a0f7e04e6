// SPDX-License-Identifier: Apache-2.0
#pragma once
// The closed loop: steps the simulation clock in servo periods, moves the
// world and the plant, lets the guider under test run what is due (it grabs
// frames from the WorldCamera, reads ultrasonics, commands the PlantDrive),
// and records ground truth against what the guider believed.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/camera_model.hpp"
#include "core/message.hpp"
#include "hal/camera.hpp"
#include "hal/drive.hpp"
#include "hal/params.hpp"
#include "hal/range_sensor.hpp"
#include "hal/sim/stepped_clock.hpp"
#include "sim/devices.hpp"

namespace followd::sim {

/// The system under test as the simulator sees it: the daemon's pipeline in
/// its stepped single-thread mode, built on the simulator's devices.
class SteppedGuider {
 public:
  virtual ~SteppedGuider() = default;
  /// The control interface's "start": follow the person in `box` (pixels in
  /// the frame the camera delivers next). False when refused.
  virtual bool start(const core::Box& box) = 0;
  /// Runs what is due at the clock's now (a frame at the camera rate, a
  /// servo tick every servo period). Must not advance the clock.
  virtual void step() = 0;
  /// What the vision worker last concluded (box, state, capture stamp).
  [[nodiscard]] virtual core::Measurement measurement() const = 0;
  /// Follow state machine state, for logs and video ("FOLLOW", "SEARCH", ...).
  [[nodiscard]] virtual std::string state_name() const = 0;
};

/// Devices the guider is built on; owned by run_scenario().
struct SimDevices {
  hal::sim::SteppedClock& clock;
  WorldCamera& camera;
  PlantDrive& drive;
  hal::RangeSensor& range;  ///< hal::sim::SimRangeSensor over ultrasonic_truth()
  const World& world;
  const DiffDrivePlant& plant;
  SimTime time;
};

using GuiderFactory = std::function<std::unique_ptr<SteppedGuider>(SimDevices&)>;

struct RunOptions {
  double servo_period_s = 0.01;  ///< loop step (the servo rate, 100 Hz)
  double speed = 0.0;            ///< 0: as fast as possible; 1: real time; x: x times real time
  std::string video_path;        ///< camera video with overlays (empty: none)
  std::string plot_path;         ///< top-down PNG of the trajectories (empty: none)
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

/// The parts of the daemon configuration the simulator itself needs.
struct SimConfig {
  core::CameraParams camera;       ///< the renderer uses the same intrinsics and mounting
  core::RobotParams robot;         ///< the plant uses the same wheel geometry
  hal::RangeParams range;          ///< noise, median, limits of the simulated sensors
  double follow_distance_m = 2.0;  ///< the band the metrics score against
  double follow_band_m = 0.5;
};

/// Runs `scenario` to its end with the guider from `make_guider`.
[[nodiscard]] RunResult run_scenario(const Scenario& scenario, const SimConfig& config,
                                     const GuiderFactory& make_guider, const RunOptions& options);

/// Draws the top-down plot of a run.
void write_plot(const std::string& path, const World& world, const Trajectories& paths);

}  // namespace followd::sim
