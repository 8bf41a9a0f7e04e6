// SPDX-License-Identifier: Apache-2.0
// followd-presence-eval: how often the presence check (redetect/presence_check.hpp)
// finds the person on the ground-truth box of OTB-layout sequences, how often
// it "finds" one on a background box of the same size beside the person (a
// lock on background it would not catch), its time per check, and the false
// losses a check period and miss count would cause on the person (every
// phase of the period averaged).
//
//   followd-presence-eval [--period 0.25] [--misses 24] [--fps 30] [--json F] ../shared/data/*/
//   followd-presence-eval --sim tools/sim/scenarios/quick.toml [--fy 450] [--distance 2]
// With --sim the "sequence" is the simulator's rendering of the scenario's
// target seen from a robot that follows it perfectly (`--distance` behind
// it, facing it), at the camera rate, with its true box.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <opencv2/imgcodecs.hpp>

#include "core/statistics.hpp"
#include "redetect/detector.hpp"
#include "redetect/presence_check.hpp"
#include "sequence.hpp"
#include "sim/renderer.hpp"
#include "sim/scenario.hpp"
#include "sim/world.hpp"

namespace {

using followd::core::Box;
namespace rd = followd::redetect;

/// One check on `box` of `frame`, as PresenceCheck::update runs it.
bool check(rd::PresenceCheck& presence, rd::Detector& detector, const cv::Mat& frame, const Box& box,
           std::vector<rd::Detection>& found, std::vector<double>& ms) {
  const auto t0 = std::chrono::steady_clock::now();
  detector.detect(frame, {presence.region(box, frame.size()), box.h_px}, found);
  ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  return presence.covers(box, found);
}

/// Loss events when a check runs every `step` frames and, after a first hit,
/// the miss run PresenceCheck needs at the hit rate seen so far (at least
/// `params.presence_misses`, redetect::misses_needed) declares the loss (the
/// run restarts after one), averaged over the phases of the period.
double loss_events(const std::vector<bool>& hit, int step, const rd::LossParams& params) {
  double total = 0.0;
  for (int phase = 0; phase < step; ++phase) {
    std::int64_t run = 0;
    std::int64_t checks = 0;
    std::int64_t hits = 0;
    std::int64_t checks_to_last_hit = 0;
    for (std::size_t f = static_cast<std::size_t>(phase); f < hit.size();
         f += static_cast<std::size_t>(step)) {
      ++checks;
      if (hit[f]) {
        ++hits;
        checks_to_last_hit = checks;
      }
      run = hit[f] ? 0 : run + 1;
      if (hits > 0 && run >= rd::misses_needed(params, hits, checks_to_last_hit, params.presence_misses)) {
        total += 1.0;
        run = 0;
      }
    }
  }
  return total / step;
}

/// The scenario's target seen from `distance_m` behind it (facing it), one
/// frame per camera period, with its true box; frames where the box is not
/// wholly in the image are left out unless `clipped` (then the box is the
/// part in the image, as the simulator's truth: a person cut off by the
/// image edge, when the robot is close).
followd::eval::Sequence render_sim(const std::string& path, const followd::core::CameraParams& cam,
                                   double distance_m, double max_s, const std::string& save, bool clipped,
                                   const std::string& figures) {
  namespace sim = followd::sim;
  sim::Scenario scenario = sim::load_scenario(path);
  if (!figures.empty()) scenario.figures = figures;
  const sim::World world(scenario);
  sim::Renderer renderer(world, cam);
  followd::eval::Sequence seq;
  seq.name = "sim:" + world.scenario().name;
  const std::size_t target = world.target_index();
  const double end = std::min(world.duration_s(), max_s);
  for (double t = 0.0; t < end; t += 1.0 / cam.rate_hz) {
    const sim::PersonState s = world.person(target, t);
    const sim::Pose2 robot{s.position.x - distance_m * std::cos(s.heading_rad),
                           s.position.y - distance_m * std::sin(s.heading_rad), s.heading_rad};
    const auto box = sim::person_box(cam, sim::camera_pose(cam, robot), world.scenario().people[target], s);
    if (!box) continue;
    if (!clipped && (box->x_px <= 0.0 || box->y_px <= 0.0 || box->right_px() >= cam.width_px ||
                     box->bottom_px() >= cam.height_px))
      continue;
    cv::Mat frame;
    renderer.render(robot, t, frame);
    if (!save.empty() && seq.frames.empty()) cv::imwrite(save, frame);
    seq.frames.push_back(frame);
    seq.truth.push_back(*box);
  }
  return seq;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"presence check: hit rate on people and on background, false losses per period/miss count"};
  std::vector<std::string> dirs;
  rd::RedetectParams params;
  double fps = 30.0;
  std::string json_path;
  app.add_option("sequences", dirs, "OTB-layout sequence folders");
  std::string sim_path;
  std::string save;
  followd::core::CameraParams cam;
  double distance_m = 2.0;
  double max_s = 120.0;
  app.add_option("--sim", sim_path, "a simulator scenario file instead of sequences");
  app.add_option("--fy", cam.fy_px, "--sim: focal length in px (fx = fy)");
  app.add_option("--distance", distance_m, "--sim: robot distance behind the target, m");
  app.add_option("--max-s", max_s, "--sim: simulated seconds at most");
  app.add_option("--save", save, "--sim: write the first frame here (PNG)");
  bool clipped = false;
  app.add_flag("--clipped", clipped, "--sim: keep frames where the person is cut off by the image edge");
  std::string figures;
  app.add_option("--figures", figures, "--sim: 'blocks' or 'human' figures (default: the scenario's)")
      ->check(CLI::IsMember({"blocks", "human"}));
  bool no_pad = false;
  app.add_flag("--no-pad", no_pad, "clip the region to the image instead of padding it (presence_pad false)");
  app.add_option("--period", params.loss.presence_period_s, "seconds between checks");
  app.add_option("--misses", params.loss.presence_misses, "fewest misses in a row that declare the loss");
  app.add_option("--max-misses", params.loss.presence_max_misses, "most misses a loss ever needs");
  app.add_option("--false-loss", params.loss.presence_false_loss,
                 "chance of the miss run for a target at its hit rate");
  app.add_option("--margin", params.loss.presence_margin, "region margin, box heights");
  app.add_option("--overlap", params.loss.presence_overlap, "overlap of the smaller box for a hit");
  app.add_option("--fps", fps, "frame rate of the sequences");
  app.add_option("--hit-threshold", params.detector.hit_threshold, "HOG SVM margin");
  app.add_option("--json", json_path, "write the figures as JSON");
  CLI11_PARSE(app, argc, argv);
  params.loss.presence_pad = !no_pad;

  rd::HogPeopleDetector detector(params.detector, params.rules.max_size_ratio);
  rd::PresenceCheck presence(params.loss, detector);
  std::vector<rd::Detection> found;
  const int step = std::max(1, static_cast<int>(std::lround(params.loss.presence_period_s * fps)));
  const int misses = static_cast<int>(params.loss.presence_misses);
  nlohmann::json out;
  fmt::print(
      "check every {} frames ({:.2f} s at {} fps), loss after {}-{} misses by the hit rate (false-loss "
      "chance {}); margin {} heights, overlap {}, region {}\n",
      step, step / fps, fps, misses, params.loss.presence_max_misses, params.loss.presence_false_loss,
      params.loss.presence_margin, params.loss.presence_overlap,
      params.loss.presence_pad ? "padded beyond the image" : "clipped to the image");
  fmt::print("{:<18} {:>6} {:>9} {:>13} {:>11} {:>10} {:>11} {:>8} {:>8}\n", "sequence", "frames", "person",
             "longest miss", "background", "bg frames", "false loss", "ms p50", "ms p95");
  double events_all = 0.0;
  double minutes_all = 0.0;
  std::vector<std::vector<bool>> hits_all;
  cam.fx_px = cam.fy_px;
  if (!sim_path.empty()) dirs = {sim_path};
  for (const auto& dir : dirs) {
    std::string error;
    const auto seq =
        sim_path.empty()
            ? followd::eval::load_sequence(dir, error)
            : std::optional(render_sim(sim_path, cam, distance_m, max_s, save, clipped, figures));
    if (!seq || seq->frames.empty()) {
      fmt::print(stderr, "{}: {}\n", dir, seq ? "no frame with the whole target in view" : error);
      return 2;
    }
    std::vector<bool> hit;
    std::vector<double> ms;
    long bg_checks = 0;
    long bg_hits = 0;
    int run = 0;
    int longest = 0;
    for (std::size_t f = 0; f < seq->frames.size(); ++f) {
      const cv::Mat& frame = seq->frames[f];
      const Box& truth = seq->truth[f];
      hit.push_back(check(presence, detector, frame, truth, found, ms));
      run = hit.back() ? 0 : run + 1;
      longest = std::max(longest, run);
      // Background: the same box 1.5 widths to the side, wholly inside the
      // image and clear of the person (other people may stand there).
      for (const double side : {-1.5, 1.5}) {
        Box bg = truth;
        bg.x_px += side * truth.w_px;
        if (bg.x_px < 0.0 || bg.right_px() > frame.cols || followd::core::iou(bg, truth) > 0.0) continue;
        ++bg_checks;
        std::vector<double> ignored;
        if (check(presence, detector, frame, bg, found, ignored)) ++bg_hits;
      }
    }
    hits_all.push_back(hit);
    const double person_rate =
        static_cast<double>(std::count(hit.begin(), hit.end(), true)) / static_cast<double>(hit.size());
    const double events = loss_events(hit, step, params.loss);
    const double minutes = static_cast<double>(hit.size()) / fps / 60.0;
    events_all += events;
    minutes_all += minutes;
    const double bg_rate =
        bg_checks > 0 ? static_cast<double>(bg_hits) / static_cast<double>(bg_checks) : 0.0;
    fmt::print("{:<18} {:>6} {:>9.3f} {:>10.1f} s {:>11.3f} {:>10} {:>11.2f} {:>8.1f} {:>8.1f}\n", seq->name,
               hit.size(), person_rate, longest / fps, bg_rate, bg_checks, events,
               followd::core::percentile(ms, 0.5), followd::core::percentile(ms, 0.95));
    out["sequences"][seq->name] = {{"frames", hit.size()},
                                   {"person_hit_rate", person_rate},
                                   {"longest_miss_s", longest / fps},
                                   {"background_hit_rate", bg_rate},
                                   {"background_checks", bg_checks},
                                   {"false_losses", events},
                                   {"ms_p50", followd::core::percentile(ms, 0.5)},
                                   {"ms_p95", followd::core::percentile(ms, 0.95)}};
  }
  fmt::print("false losses: {:.2f} in {:.1f} min of video ({:.2f} per min)\n", events_all, minutes_all,
             events_all / minutes_all);
  // The choice: false losses on all sequences for other periods and for the
  // absence (misses in a row x period) that declares the loss.
  const std::vector<double> periods{0.1, 0.25, 0.5, 1.0};
  const std::vector<double> absences{2.0, 3.0, 4.0, 6.0, 8.0, 10.0};
  fmt::print(
      "false losses on all sequences by period (rows) and least absence = presence_misses x period "
      "(columns):\n{:>8}",
      "");
  for (const double a : absences) fmt::print(" {:>5.0f} s", a);
  fmt::print("\n");
  for (const double p : periods) {
    const int s = std::max(1, static_cast<int>(std::lround(p * fps)));
    fmt::print("{:>6.2f} s", p);
    for (const double a : absences) {
      rd::LossParams grid = params.loss;
      grid.presence_misses = std::max(1L, std::lround(a / p));
      grid.presence_max_misses = std::max(grid.presence_misses, grid.presence_max_misses);
      double e = 0.0;
      for (const auto& h : hits_all) e += loss_events(h, s, grid);
      fmt::print(" {:>7.2f}", e);
      out["grid"][fmt::format("{:.2f}", p)][fmt::format("{:.0f}", a)] = e;
    }
    fmt::print("\n");
  }
  out["false_losses"] = events_all;
  out["minutes"] = minutes_all;
  out["period_s"] = step / fps;
  out["misses"] = misses;
  if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
  return 0;
}
