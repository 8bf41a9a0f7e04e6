// SPDX-License-Identifier: Apache-2.0
// followd-sim-detect: does the daemon's people detector see the simulator's
// people? Every person of each scenario (target and distractors, in their
// clothes) is put alone on that scenario's background in front of the
// robot's start pose at each distance, standing, walking away (4 gait
// phases) and walking towards the camera (2 phases); the configured HOG
// detector runs as the presence check and as a re-detection strip
// (sim/people_check.hpp). Prints the hit rates per distance.
//
//   followd-sim-detect [--config F] [--figures blocks human] [--scenario NAME ...] [--distance 2 ...]
//                      [--save DIR] [--json PREFIX]
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/people_check.hpp"
#include "sim/renderer.hpp"
#include "sim/world.hpp"

#ifndef FOLLOWD_SCENARIO_DIR
#define FOLLOWD_SCENARIO_DIR "tools/sim/scenarios"
#endif

namespace {

struct Tally {
  int n = 0, presence = 0, strip = 0, false_strip = 0;
  void add(const followd::sim::PeopleCheckResult& r) {
    ++n;
    presence += r.presence;
    strip += r.strip;
    false_strip += r.strip_false > 0;
  }
  [[nodiscard]] double rate(int k) const { return n > 0 ? static_cast<double>(k) / n : 0.0; }
};

void run(const followd::app::Config& config, const std::string& figures,
         const std::vector<std::string>& scenarios, const std::vector<double>& distances,
         const std::string& save_dir, const std::string& json_path) {
  using namespace followd;
  if (!save_dir.empty()) std::filesystem::create_directories(save_dir);
  struct Motion {
    const char* name;
    double speed, phase;
    bool towards;
  };
  const std::vector<Motion> motions{{"stand", 0.0, 0.0, false},   {"away0", 1.2, 0.0, false},
                                    {"away25", 1.2, 0.25, false}, {"away50", 1.2, 0.5, false},
                                    {"away75", 1.2, 0.75, false}, {"towards0", 1.2, 0.0, true},
                                    {"towards50", 1.2, 0.5, true}};
  std::map<std::pair<std::string, double>, Tally> by_role;  // (role, distance)
  std::map<std::string, Tally> by_motion;                   // 2-6 m
  nlohmann::json trials = nlohmann::json::array();
  double render_ms = 0.0;
  int renders = 0;
  for (const auto& name : scenarios) {
    sim::Scenario sc = sim::load_scenario(std::filesystem::path(FOLLOWD_SCENARIO_DIR) / (name + ".toml"));
    sc.figures = figures;
    for (const auto& person : sc.people)
      for (double d : distances)
        for (const auto& m : motions) {
          const sim::Placement where{d, 0.0, m.speed, m.phase, m.towards};
          cv::Mat img;
          const auto r = sim::check_person(sc, person, where, config, save_dir.empty() ? nullptr : &img);
          if (!r) continue;
          render_ms += r->render_ms;
          ++renders;
          const std::pair<std::string, double> key(person.role, d);
          by_role[key].add(*r);
          if (d >= 2.0 && d <= 6.0) by_motion[m.name].add(*r);
          trials.push_back(
              {{"figures", figures},
               {"scenario", name},
               {"person", person.name},
               {"role", person.role},
               {"distance_m", d},
               {"motion", m.name},
               {"box_h_px", r->truth.h_px},
               {"clipped", r->clipped},
               {"presence", r->presence},
               // The detection against the true box (HOG's box bias, presence_check.hpp).
               {"presence_box", r->presence_box ? nlohmann::json{r->presence_box->x_px, r->presence_box->y_px,
                                                                 r->presence_box->w_px, r->presence_box->h_px}
                                                : nlohmann::json(nullptr)},
               {"truth", {r->truth.x_px, r->truth.y_px, r->truth.w_px, r->truth.h_px}},
               {"strip", r->strip},
               {"strip_best_iou", r->strip_best_iou},
               {"strip_false", r->strip_false}});
          if (!save_dir.empty()) {
            cv::rectangle(img, cv::Rect2d(r->truth.x_px, r->truth.y_px, r->truth.w_px, r->truth.h_px),
                          r->presence ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255), 1);
            cv::imwrite((std::filesystem::path(save_dir) /
                         fmt::format("{}_{}_{}_{:.1f}m_{}.png", figures, name, person.name, d, m.name))
                            .string(),
                        img);
          }
        }
  }
  fmt::print("people drawn as {}\n", figures);
  fmt::print("{:<10} {:>6} {:>5} {:>9} {:>7} {:>11}\n", "role", "dist_m", "n", "presence", "strip",
             "false_strip");
  for (const auto& [key, t] : by_role)
    fmt::print("{:<10} {:>6.1f} {:>5} {:>9.2f} {:>7.2f} {:>11.2f}\n", key.first, key.second, t.n,
               t.rate(t.presence), t.rate(t.strip), t.rate(t.false_strip));
  fmt::print("by motion, 2-6 m, all people:\n");
  for (const auto& [motion, t] : by_motion)
    fmt::print("{:<10} {:>5} presence {:.2f} strip {:.2f}\n", motion, t.n, t.rate(t.presence),
               t.rate(t.strip));
  fmt::print("render {:.2f} ms per frame (mean of {}, wall)\n", renders > 0 ? render_ms / renders : 0.0,
             renders);
  if (!json_path.empty()) std::ofstream(json_path + "." + figures + ".json") << trials.dump(1) << '\n';
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hit rates of the people detector on the simulator's rendered people"};
  std::string config_path, save_dir, json_path;
  std::vector<std::string> scenarios;
  for (const char* name : {"quick", "straight", "square", "stop_and_go", "pillar", "corner", "crossing",
                           "lookalike", "lighting", "gone"})
    scenarios.emplace_back(name);
  std::vector<double> distances{1.5, 2.0, 3.0, 4.0, 6.0, 8.0};
  std::vector<std::string> figures{"blocks", "human"};
  app.add_option("--config", config_path, "daemon configuration (default: the built-in defaults)");
  app.add_option("--scenario", scenarios, "scenario names (tools/sim/scenarios/NAME.toml)");
  app.add_option("--distance", distances, "distances ahead of the camera, m");
  app.add_option("--save", save_dir, "write every rendered image with the boxes to this folder");
  app.add_option("--figures", figures, "figure models to measure, each in turn (blocks, human)")
      ->check(CLI::IsMember({"blocks", "human"}));
  app.add_option("--json", json_path, "write every trial to JSON-PREFIX.<figures>.json");
  CLI11_PARSE(app, argc, argv);
  try {
    followd::app::Config config;  // the built-in defaults (= the shipped config/followd.toml)
    if (!config_path.empty()) config = followd::app::load_config(config_path);
    for (const auto& f : figures) run(config, f, scenarios, distances, save_dir, json_path);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
