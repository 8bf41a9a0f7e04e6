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
#include <cstdio>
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
/// frames at 30 Hz and compares the box height with the true one. The
/// camera stands at the scenario's robot pose, or with `follow_m` > 0 it
/// moves with the target, `follow_m` behind it along its heading (a robot
/// holding its distance perfectly: the person's size stays, the background
/// grows as the camera passes it).
ScaleRun track_scenario(const std::filesystem::path& file, const TrackerParams& params, int frames,
                        double follow_m = 0.0) {
  const sim::Scenario s = sim::load_scenario(file);
  const sim::World world(s);
  const core::CameraParams cam;  // the configuration's default camera
  sim::Renderer renderer(world, cam);
  const std::size_t target = world.target_index();
  KcfTracker tracker(params);
  ScaleRun run;
  cv::Mat img;
  for (int k = 0; k < frames; ++k) {
    const double t = k / 30.0;
    const sim::PersonState person = world.person(target, t);
    sim::Pose2 robot{s.robot.x_m, s.robot.y_m, s.robot.yaw_deg * std::numbers::pi / 180.0};
    if (follow_m > 0.0) {
      robot = {person.position.x - follow_m * std::cos(person.heading_rad),
               person.position.y - follow_m * std::sin(person.heading_rad), person.heading_rad};
    }
    const sim::CameraPose pose = sim::camera_pose(cam, robot);
    renderer.render(robot, t, img);
    const auto truth = sim::person_box(cam, pose, s.people[target], person);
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
  std::printf("box height / true: worst |ratio - 1| %.3f at frame %d, end ratio %.3f\n", run.worst,
              run.worst_frame, run.end_ratio);
  return run;
}

TEST(TrackerOnHumanFigures, box_height_follows_a_person_walking_nearer_and_away) {
  // human_near_far.toml: the person stands 3 m away (262 px tall), walks to
  // 1.8 m (438 px, 1.67x) in 2 s, pauses 1.5 s, then walks away to 5 m
  // (158 px, 0.36x of the closest). 270 frames (9 s) cover the approach, the
  // pause and the walk away to about 4.4 m. Measured (2026-12-12): worst
  // error 0.15 (frame 90) with the shipped scale_model_area 4096; with the former 256
  // 0.88: the box stayed at 0.73 of the person at 1.8 m and ended at 1.87x.
  // Session 9 (scale_learning_rate 0.01 after a running mean): 0.118 (frame 86).
  // Bound: within 25 % at every frame.
  const ScaleRun run =
      track_scenario(kSource / "tools/sim-sequence/scenarios/human_near_far.toml", TrackerParams{}, 270);
  EXPECT_LT(run.worst, 0.25) << "worst at frame " << run.worst_frame << ", end ratio " << run.end_ratio;
}

// The cheap reproduction of the long walk's growth (box / true 1.05 -> 1.3
// in 25 s at 2.2 m, until the presence check's re-anchor at 20 %).
TEST(TrackerOnHumanFigures, box_height_holds_while_the_camera_walks_behind_the_person) {
  // straight.toml: the person walks 15.5 m down a street at 0.5 m/s; the
  // camera follows 2.2 m behind (the servo's set point plus a lag), so the
  // person's true height stays ~350 px while the paving, walls and trees
  // expand around them in the image. 750 frames (25 s). The box grew
  // steadily with scale_learning_rate 0.025, its bottom edge sinking into the
  // flowing ground while the head edge held: worst 0.121 (1.121x at the end,
  // 1.167x at 31 s). With plain asphalt instead of paving, or with the camera
  // standing still, the ratio stayed within 0.96-1.01; the translation filter
  // alone (use_scale off) holds the box within 9 px. The scale filter reads
  // background that expands around the target (the camera moves toward it)
  // as target growth, the more the more recent its model's frames are.
  // Measured (2026-12-13, worst / end): rate 0.015 0.074 / 1.074, 0.01
  // 0.067 / 1.048; shipped, 0.01 after a running mean of the first 100
  // frames: 0.063 (frame 98) / 1.058. The screening mask over the box on the
  // scale samples barely helped (0.102 at 0.025, 0.083 at 0.01 + running
  // mean: the prior keeps the ground between the feet), not shipped.
  // Bound: within 10 %.
  const ScaleRun run =
      track_scenario(kSource / "tools/sim/scenarios/straight.toml", TrackerParams{}, 750, 2.2);
  EXPECT_LT(run.worst, 0.1) << "worst at frame " << run.worst_frame << ", end ratio " << run.end_ratio;
}

}  // namespace
}  // namespace followd::track
