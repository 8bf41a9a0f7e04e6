// SPDX-License-Identifier: Apache-2.0
#pragma once
// A simulator scenario: the world (ground, walls, boxes, trees, posters),
// the people and their walks, lighting, and the simulated robot's plant and
// ultrasonic sensors. Loaded from TOML with the configuration's validating
// loader (describe() below); files live in tools/sim/scenarios/.
//
// World frame: x east, y north, z up, metres; yaw counter-clockwise from +x.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/fields.hpp"

namespace followd::sim {

struct Waypoint {
  double x_m = 0.0;
  double y_m = 0.0;
  double speed_m_s = 0.35;  ///< walking speed on the leg that ends here
  double pause_s = 0.0;     ///< standing still on arrival
};

struct PersonSpec {
  std::string name = "person";
  std::string role = "distractor";  ///< target | distractor
  std::vector<double> shirt_rgb{200, 40, 40};
  std::vector<double> trousers_rgb{40, 40, 70};
  std::string pattern = "plain";  ///< plain | stripes | checks
  double height_m = 1.75;
  double start_s = 0.0;  ///< stands at the first waypoint until then
  int laps = 1;          ///< walks the waypoints this many times (0: forever); closes the loop
  std::vector<Waypoint> waypoints;
};

/// A vertical textured wall from (x0, y0) to (x1, y1); its front faces left
/// of the direction 0 -> 1 but it is drawn from both sides.
struct WallSpec {
  double x0_m = 0.0, y0_m = 0.0, x1_m = 1.0, y1_m = 0.0;
  double bottom_m = 0.0;
  double height_m = 3.0;          ///< top edge above ground
  std::string texture = "brick";  ///< brick | concrete | hedge | poster | glass
};

/// A box standing on the ground: pillars, parked vans, kiosks, bins.
struct BoxSpec {
  double x_m = 0.0, y_m = 0.0;
  double width_m = 0.4, depth_m = 0.4, height_m = 3.0;
  double yaw_deg = 0.0;
  std::string texture = "concrete";  ///< concrete | metal | bark | brick | poster
};

struct TreeSpec {
  double x_m = 0.0, y_m = 0.0;
  double trunk_m = 0.3;  ///< trunk width
  double height_m = 5.0;
};

/// Global brightness change over time (clouds, a lamp switched off).
struct LightingEvent {
  double start_s = 0.0;
  double ramp_s = 2.0;
  double gain = 0.5;  ///< brightness factor reached at start_s + ramp_s
};

/// A shaded region (underpass, arcade): brightness while the camera is in it.
struct ShadeRegion {
  double x0_m = 0.0, y0_m = 0.0, x1_m = 1.0, y1_m = 1.0;
  double gain = 0.5;
};

struct RobotSimSpec {
  double x_m = 0.0, y_m = 0.0, yaw_deg = 0.0;  ///< start pose
  double body_radius_m = 0.3;                  ///< footprint for clearance and ray casts
  double motor_lag_s = 0.08;                   ///< first-order wheel speed lag
  double max_wheel_rad_s = 20.0;               ///< motor speed limit
  double max_wheel_accel_rad_s2 = 40.0;
  double slip_noise = 0.03;  ///< relative wheel slip (std dev)
};

struct CameraEffects {
  double shake_deg = 0.0;    ///< RMS camera pitch/roll/yaw jitter
  double noise_sigma = 2.0;  ///< image noise, grey levels
};

struct Scenario {
  std::string name;
  std::string description;
  double duration_s = 30.0;  ///< 0: until the target's walk ends (+ 3 s)
  std::int64_t seed = 1;
  std::string ground = "paving";  ///< paving | grass | asphalt
  /// How people are drawn: "human" (sim/figure.hpp: human proportions,
  /// found by OpenCV's HOG people detector as real people are, so the
  /// presence check and re-detection work as on a street) or "blocks" (boxes
  /// HOG almost never finds: the old model, kept to compare). `followd sim
  /// --figures` overrides it.
  std::string figures = "human";
  RobotSimSpec robot;
  CameraEffects camera;
  std::vector<PersonSpec> people;
  std::vector<WallSpec> walls;
  std::vector<BoxSpec> boxes;
  std::vector<TreeSpec> trees;
  std::vector<LightingEvent> lighting;
  std::vector<ShadeRegion> shade;
};

void describe(core::FieldVisitor& f, Scenario& s);

/// Loads a scenario file with the configuration's validating loader (errors
/// name file:line:key).
[[nodiscard]] Scenario load_scenario(const std::filesystem::path& path);

}  // namespace followd::sim
