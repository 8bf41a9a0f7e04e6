// SPDX-License-Identifier: Apache-2.0
#pragma once
// Does the daemon's people detector see the simulator's people? One person
// (a scenario's target or distractor, with their clothes) is placed alone in
// a scenario's static world in front of the robot's start pose, standing or
// in mid-stride, rendered, and the configured HOG detector is run the two
// ways the daemon runs it: the presence check (the region around the
// person's box, redetect/presence_check.hpp) and a re-detection strip (the
// full image width at the person's height; a hit by the presence check's
// rule, a detection elsewhere is a false one). Used by `followd-sim-detect` and the test
// that rendered people are detected (tests/integration/sim).
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "app/config.hpp"
#include "core/geometry.hpp"
#include "sim/scenario.hpp"

namespace followd::sim {

struct Placement {
  double distance_m = 2.0;  ///< ahead of the camera, along its axis
  double lateral_m = 0.0;   ///< to the camera's left
  /// Walking speed (0: standing); the person walks away from the camera.
  double speed_m_s = 0.0;
  /// Gait phase at the sample, as a fraction of a cycle (two steps).
  double phase = 0.0;
  bool facing_camera = false;  ///< walking (or standing) towards the camera
};

struct PeopleCheckResult {
  core::Box truth{};                      ///< the person's true box in the image
  bool clipped = false;                   ///< the person reaches out of the image (e.g. the feet at 1.5 m)
  double visibility = 0.0;                ///< of the person (sim::person_visibility)
  bool presence = false;                  ///< the presence check found a person on the true box
  std::optional<core::Box> presence_box;  ///< the detection that is the person (when presence)
  bool strip = false;           ///< a re-detection strip found the person (a detection that covers() it)
  double strip_best_iou = 0.0;  ///< the best IoU of a strip detection with the true box
  int strip_false = 0;          ///< strip detections elsewhere (not on the person)
  double render_ms = 0.0;       ///< wall time of the render (not for pass/fail)
};

/// Renders `person` alone in `background`'s static world (its walls, boxes,
/// trees, ground, lighting at t = 0) at `where` relative to the robot's
/// start pose and runs the detector of `config`. nullopt when the person is
/// not in the image or less than 90 % visible (a wall in the way).
/// `image`: if given, receives the rendered frame.
[[nodiscard]] std::optional<PeopleCheckResult> check_person(const Scenario& background,
                                                            const PersonSpec& person, const Placement& where,
                                                            const app::Config& config,
                                                            cv::Mat* image = nullptr);

}  // namespace followd::sim
