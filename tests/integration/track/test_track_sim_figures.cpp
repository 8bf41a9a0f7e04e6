// SPDX-License-Identifier: Apache-2.0
// The tracker's scale on the simulator's human figures (shaded clothes,
// sharp outline; the figures OpenCV's people detector finds like real
// people), rendered open loop as followd-sim-sequence does: the camera
// stands still at the robot's start pose and the person walks nearer and
// away again. This is the first link of the closed loop's failure with human
// figures: a box that stays small while the person comes nearer makes the
// robot drive into them.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include <gtest/gtest.h>

#include "sim/renderer.hpp"
#include "sim/scenario.hpp"
#include "sim/world.hpp"
#include "track/kcf_tracker.hpp"

namespace followd::track {
namespace {

const std::filesystem::path kSource(FOLLOWD_SOURCE_DIR);

struct ScaleRun {
  double worst = 0.0;  ///< largest |box height / true height - 1|
  int worst_frame = 0;
  double end_ratio = 1.0;
};

/// Tracks the scenario's target from its true box at frame 0 for `frames`
/// frames at 30 Hz and compares the box height with the true one.
ScaleRun track_scenario(const std::string& file, const TrackerParams& params, int frames) {
  const sim::Scenario s = sim::load_scenario(kSource / "tools/sim-sequence/scenarios" / file);
  const sim::World world(s);
  const core::CameraParams cam;  // the configuration's default camera
  sim::Renderer renderer(world, cam);
  const sim::Pose2 robot{s.robot.x_m, s.robot.y_m, s.robot.yaw_deg * std::numbers::pi / 180.0};
  const sim::CameraPose pose = sim::camera_pose(cam, robot);
  const std::size_t target = world.target_index();
  KcfTracker tracker(params);
  ScaleRun run;
  cv::Mat img;
  for (int k = 0; k < frames; ++k) {
    const double t = k / 30.0;
    renderer.render(robot, t, img);
    const auto truth = sim::person_box(cam, pose, s.people[target], world.person(target, t));
    if (!truth) {
      ADD_FAILURE() << "the target is out of view at frame " << k;
      return run;
    }
    if (k == 0) {
      EXPECT_TRUE(tracker.init(img, *truth));
      continue;
    }
    const TrackResult r = tracker.update(img);
    const double ratio = r.box.h_px / truth->h_px;
    if (std::abs(ratio - 1.0) > run.worst) {
      run.worst = std::abs(ratio - 1.0);
      run.worst_frame = k;
    }
    run.end_ratio = ratio;
  }
  return run;
}

TEST(TrackerOnHumanFigures, box_height_follows_a_person_walking_nearer_and_away) {
  // human_near_far.toml: the person stands 3 m away (262 px tall), walks to
  // 1.8 m (438 px, 1.67x) in 2 s, pauses 1.5 s, then walks away to 5 m
  // (158 px, 0.36x of the closest). 270 frames (9 s) cover the approach, the
  // pause and the walk away to about 4.4 m. Measured (2026-12-12): worst
  // error 0.15 (frame 90) with the shipped scale_model_area 4096; with the former 256
  // 0.88: the box stayed at 0.73 of the person at 1.8 m and ended at 1.87x.
  // Bound: within 25 % at every frame.
  const ScaleRun run = track_scenario("human_near_far.toml", TrackerParams{}, 270);
  EXPECT_LT(run.worst, 0.25) << "worst at frame " << run.worst_frame << ", end ratio " << run.end_ratio;
}

}  // namespace
}  // namespace followd::track
