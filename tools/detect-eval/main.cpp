// SPDX-License-Identifier: Apache-2.0
// followd-detect-eval: precision, recall (IoU >= 0.5) and time per pass of the
// re-detection people detector on a video with MOT ground truth (PETS09-S2L1:
// vtest.avi from Debian's opencv-doc + MOT15 gt.txt, MOT frame n = video
// frame n-1). Two modes:
//   full   : the whole frame, person size unknown (the detector's upscale);
//   region : per ground-truth person, a search region around it with its
//            height known, as the re-detector runs it after a loss.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/statistics.hpp"
#include "redetect/detector.hpp"

namespace {

using followd::core::Box;
using followd::redetect::Detection;

struct GtBox {
  Box box;
  int id = 0;
  bool care = true;  // MOT conf 0: an ignore region, neither a miss nor a false positive
};

std::map<int, std::vector<GtBox>> load_mot(const std::string& path, double scale_x, double scale_y) {
  std::map<int, std::vector<GtBox>> frames;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ls(line);
    int frame = 0;
    int id = 0;
    double x = 0, y = 0, w = 0, h = 0, conf = 1;
    if (!(ls >> frame >> id >> x >> y >> w >> h >> conf)) continue;
    // MOT boxes are 1-based pixels; video frame index = MOT frame - 1.
    frames[frame - 1].push_back(
        {Box{(x - 1.0) * scale_x, (y - 1.0) * scale_y, w * scale_x, h * scale_y}, id, conf > 0.0});
  }
  return frames;
}

struct Counts {
  long tp = 0;
  long fp = 0;
  long fn = 0;
};

/// Greedy one-to-one matching by IoU, highest first.
void score(const std::vector<Detection>& dets, const std::vector<const GtBox*>& gts, Counts& c) {
  std::vector<bool> gt_used(gts.size(), false);
  std::vector<bool> det_used(dets.size(), false);
  struct Pair {
    double iou;
    std::size_t d;
    std::size_t g;
  };
  std::vector<Pair> pairs;
  for (std::size_t d = 0; d < dets.size(); ++d)
    for (std::size_t g = 0; g < gts.size(); ++g) {
      const double v = followd::core::iou(dets[d].box, gts[g]->box);
      if (v >= 0.5) pairs.push_back({v, d, g});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.iou > b.iou; });
  for (const auto& p : pairs) {
    if (gt_used[p.g] || det_used[p.d]) continue;
    gt_used[p.g] = det_used[p.d] = true;
    if (gts[p.g]->care) ++c.tp;  // a match on an ignore region counts neither way
  }
  for (std::size_t g = 0; g < gts.size(); ++g)
    if (!gt_used[g] && gts[g]->care) ++c.fn;
  for (std::size_t d = 0; d < dets.size(); ++d) {
    if (det_used[d]) continue;
    // Unmatched detections overlapping an ignore region are not false positives.
    bool on_ignored = false;
    for (const auto* g : gts)
      if (!g->care && followd::core::iou(dets[d].box, g->box) > 0.3) on_ignored = true;
    if (!on_ignored) ++c.fp;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"followd-detect-eval: people detector precision/recall and timing"};
  std::string video = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
  std::string gt_path =
      std::string(FOLLOWD_DATA_DIR_DEFAULT) + "/_pedestrian_videos/MOT15-PETS09-S2L1/gt.txt";
  std::string mode = "full";
  std::string json_path;
  int every = 5;
  int width = 0;
  int height = 0;
  followd::redetect::DetectorParams dp;
  double max_size_ratio = 1.6;
  double region_heights = 3.0;
  app.add_option("--video", video, "video file")->check(CLI::ExistingFile);
  app.add_option("--gt", gt_path, "MOT gt.txt")->check(CLI::ExistingFile);
  app.add_option("--mode", mode, "full | region")->check(CLI::IsMember({"full", "region"}));
  app.add_option("--every", every, "evaluate every N-th frame")->check(CLI::PositiveNumber);
  app.add_option("--width", width, "resize frames to this width (0: native)");
  app.add_option("--height", height, "resize frames to this height (0: native)");
  app.add_option("--upscale", dp.upscale, "magnification when the person size is unknown");
  app.add_option("--scale-step", dp.scale_step, "pyramid scale factor");
  app.add_option("--levels", dp.max_levels, "pyramid levels at most");
  app.add_option("--hit-threshold", dp.hit_threshold, "SVM margin threshold");
  app.add_option("--stride", dp.stride_px, "window stride px (multiple of 4)");
  app.add_option("--max-size-ratio", max_size_ratio, "region mode: size range around the known height");
  app.add_option("--region-heights", region_heights, "region mode: region side = this many person heights");
  app.add_option("--json", json_path, "write the figures as JSON");
  CLI11_PARSE(app, argc, argv);

  cv::VideoCapture cap(video);
  if (!cap.isOpened()) {
    std::fprintf(stderr, "followd-detect-eval: cannot open video %s\n", video.c_str());
    return 2;
  }
  const double native_w = cap.get(cv::CAP_PROP_FRAME_WIDTH);
  const double native_h = cap.get(cv::CAP_PROP_FRAME_HEIGHT);
  const double sx = width > 0 ? width / native_w : 1.0;
  const double sy = height > 0 ? height / native_h : sx;
  const auto gt = load_mot(gt_path, sx, sy);
  if (gt.empty()) {
    std::fprintf(stderr, "followd-detect-eval: no boxes in %s\n", gt_path.c_str());
    return 2;
  }
  followd::redetect::HogPeopleDetector detector(dp, max_size_ratio);

  Counts counts;
  std::vector<double> ms;
  std::vector<Detection> dets;
  cv::Mat frame;
  cv::Mat resized;
  int frames_used = 0;
  long targets = 0;        // region mode: passes, one per person
  long targets_found = 0;  // ... in which that person was detected
  // Region mode: the best-matching detection (IoU >= 0.5) against the person's
  // box, in person heights: its height, and where its top and bottom lie (HOG's box bias).
  std::vector<double> match_h, match_top, match_bottom;
  for (int index = 0; cap.read(frame); ++index) {
    if (index % every != 0) continue;
    const auto it = gt.find(index);
    if (it == gt.end()) continue;
    if (sx != 1.0 || sy != 1.0) {
      cv::resize(frame, resized, cv::Size(), sx, sy, cv::INTER_AREA);
    } else {
      resized = frame;
    }
    ++frames_used;
    std::vector<const GtBox*> all;
    for (const auto& g : it->second) all.push_back(&g);
    if (mode == "full") {
      const auto t0 = std::chrono::steady_clock::now();
      detector.detect(resized, {cv::Rect(0, 0, resized.cols, resized.rows), 0.0}, dets);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      score(dets, all, counts);
      continue;
    }
    // Region mode: one pass per cared-for person, scored against the people
    // whose centre lies in that region.
    for (const auto& target : it->second) {
      if (!target.care) continue;
      const auto c = target.box.center();
      const double side = region_heights * target.box.h_px;
      const cv::Rect roi(static_cast<int>(c.x_px - side / 2), static_cast<int>(c.y_px - side / 2),
                         static_cast<int>(side), static_cast<int>(side));
      const cv::Rect clipped = roi & cv::Rect(0, 0, resized.cols, resized.rows);
      const auto t0 = std::chrono::steady_clock::now();
      detector.detect(resized, {roi, target.box.h_px}, dets);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      std::vector<const GtBox*> inside;
      for (const auto* g : all) {
        const auto gc = g->box.center();
        if (clipped.contains(cv::Point(static_cast<int>(gc.x_px), static_cast<int>(gc.y_px))))
          inside.push_back(g);
      }
      // Detections centred outside the region are cut-off people: not scored.
      std::vector<Detection> in_region;
      for (const auto& d : dets) {
        const auto dc = d.box.center();
        if (clipped.contains(cv::Point(static_cast<int>(dc.x_px), static_cast<int>(dc.y_px))))
          in_region.push_back(d);
      }
      score(in_region, inside, counts);
      ++targets;
      const Detection* match = nullptr;
      for (const auto& d : in_region)
        if (followd::core::iou(d.box, target.box) >= 0.5 &&
            (match == nullptr ||
             followd::core::iou(d.box, target.box) > followd::core::iou(match->box, target.box)))
          match = &d;
      if (match != nullptr) {
        ++targets_found;
        const double h = target.box.h_px;
        match_h.push_back(match->box.h_px / h);
        match_top.push_back((match->box.y_px - target.box.y_px) / h);
        match_bottom.push_back((match->box.bottom_px() - target.box.bottom_px()) / h);
      }
    }
  }
  const double precision = counts.tp + counts.fp > 0
                               ? static_cast<double>(counts.tp) / static_cast<double>(counts.tp + counts.fp)
                               : 0.0;
  const double recall = counts.tp + counts.fn > 0
                            ? static_cast<double>(counts.tp) / static_cast<double>(counts.tp + counts.fn)
                            : 0.0;
  const auto plan = detector.plan({cv::Rect(), 0.0});
  nlohmann::json j = {
      {"mode", mode},
      {"frames", frames_used},
      {"frame_size", {static_cast<int>(native_w * sx), static_cast<int>(native_h * sy)}},
      {"passes", ms.size()},
      {"upscale", plan.resize},
      {"scale_step", dp.scale_step},
      {"max_levels", dp.max_levels},
      {"hit_threshold", dp.hit_threshold},
      {"stride_px", dp.stride_px},
      {"tp", counts.tp},
      {"fp", counts.fp},
      {"fn", counts.fn},
      {"precision", precision},
      {"recall", recall},
      {"target_recall",
       targets > 0 ? static_cast<double>(targets_found) / static_cast<double>(targets) : recall},
      {"match_h_ratio_p10_p50_p90",
       {followd::core::percentile(match_h, 0.1), followd::core::percentile(match_h, 0.5),
        followd::core::percentile(match_h, 0.9)}},
      {"match_top_p50", followd::core::percentile(match_top, 0.5)},
      {"match_bottom_p50", followd::core::percentile(match_bottom, 0.5)},
      {"ms_per_pass_p50", followd::core::percentile(ms, 0.5)},
      {"ms_per_pass_p95", followd::core::percentile(ms, 0.95)}};
  std::printf("%s\n", j.dump(2).c_str());
  if (!json_path.empty()) std::ofstream(json_path) << j.dump(2) << '\n';
  return 0;
}
