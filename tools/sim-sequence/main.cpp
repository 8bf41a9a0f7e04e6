// SPDX-License-Identifier: Apache-2.0
// followd-sim-sequence SCENARIO OUTDIR [--fx F] [--fy F] [--rate HZ] [--frames N]
// Writes OUTDIR/img/0001.jpg... and OUTDIR/groundtruth_rect.txt (OTB layout,
// 1-based x,y) of the scenario's target, the camera standing at the robot's
// start pose. The box is the person's (clipped to the image, as the
// simulator's truth).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/geometry.hpp"
#include "sim/renderer.hpp"
#include "sim/scenario.hpp"
#include "sim/world.hpp"

int main(int argc, char** argv) {
  using namespace followd;
  CLI::App app{"render a scenario open loop into an OTB-layout sequence"};
  std::string scenario_path, out;
  core::CameraParams cam;  // the configuration's default camera unless overridden
  double rate = 30.0;
  int frames = 0;
  app.add_option("scenario", scenario_path, "scenario TOML")->required();
  app.add_option("out", out, "output folder")->required();
  app.add_option("--fx", cam.fx_px, "focal length x, px");
  app.add_option("--fy", cam.fy_px, "focal length y, px");
  app.add_option("--rate", rate, "frames per second");
  app.add_option("--frames", frames, "frames (0: the scenario's duration)");
  CLI11_PARSE(app, argc, argv);
  try {
    const sim::Scenario s = sim::load_scenario(scenario_path);
    const sim::World world(s);
    sim::Renderer renderer(world, cam);
    const sim::Pose2 robot{s.robot.x_m, s.robot.y_m, core::deg_to_rad(s.robot.yaw_deg)};
    const sim::CameraPose pose = sim::camera_pose(cam, robot);
    const std::size_t target = world.target_index();
    const int n = frames > 0 ? frames : static_cast<int>(world.duration_s() * rate);
    std::filesystem::create_directories(std::filesystem::path(out) / "img");
    std::ofstream gt(std::filesystem::path(out) / "groundtruth_rect.txt");
    cv::Mat img;
    core::Box last{1, 1, 1, 1};
    for (int k = 0; k < n; ++k) {
      const double t = k / rate;
      renderer.render(robot, t, img);
      const auto box = sim::person_box(cam, pose, s.people[target], world.person(target, t));
      if (box) last = *box;
      gt << fmt::format("{:.2f},{:.2f},{:.2f},{:.2f}\n", last.x_px + 1.0, last.y_px + 1.0, last.w_px,
                        last.h_px);
      cv::imwrite((std::filesystem::path(out) / "img" / fmt::format("{:04d}.jpg", k + 1)).string(), img,
                  {cv::IMWRITE_JPEG_QUALITY, 95});
    }
    std::printf("%d frames -> %s\n", n, out.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
