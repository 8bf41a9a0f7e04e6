// SPDX-License-Identifier: Apache-2.0
// The tracker's ego shift (tracker.ego_shift, Tracker::camera_moved): the
// camera's own turn moves the target with the scene; the window follows it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "sequence.hpp"
#include "synthetic.hpp"
#include "track/kcf_tracker.hpp"

namespace followd::track {
namespace {

using test::compose;
using test::texture;

TrackerParams with_ego(bool on) {
  TrackerParams p;
  p.ego_shift = on;
  return p;
}

struct Pan {
  double worst_error_px = 0.0;
  double mean_error_px = 0.0;
  int lost = 0;
};

// A textured target standing still in a textured scene; the camera (a crop
// `crop_w` wide of the wide scene) pans right `speed` px a frame for
// `frames` frames, so the target moves left in the image by as much. The
// tracker is told the pan when `tell` (camera_moved), as the guider tells it
// the robot's rotation.
Pan pan_away(const TrackerParams& p, double speed, int frames, bool tell) {
  const cv::Mat scene = texture(cv::Size(1200, 240), 21, 2.0);
  cv::Mat target = texture(cv::Size(40, 80), 22, 3.0);
  target += cv::Scalar(0, 40, 0);
  const core::Box world{700.0, 80.0, 40.0, 80.0};
  const cv::Mat composed = compose(scene, target, world);
  const int crop_w = 360;
  const auto view = [&](int offset) { return composed(cv::Rect(offset, 0, crop_w, 240)).clone(); };
  int offset = 660;  // the target near the crop's left edge, 40 px in
  KcfTracker tracker(p);
  Pan out;
  if (!tracker.init(view(offset), {world.x_px - offset, world.y_px, world.w_px, world.h_px})) {
    out.worst_error_px = 1e9;
    return out;
  }
  const int step = static_cast<int>(std::lround(speed));
  for (int k = 1; k <= frames; ++k) {
    offset -= step;  // the crop moves left: the scene, the target with it, moves right
    if (tell) tracker.camera_moved({static_cast<double>(step), 0.0});
    const TrackResult r = tracker.update(view(offset));
    const core::Box truth{world.x_px - offset, world.y_px, world.w_px, world.h_px};
    const double e = core::center_distance_px(r.box, truth);
    out.worst_error_px = std::max(out.worst_error_px, e);
    out.mean_error_px += e / frames;
    if (r.lost) ++out.lost;
  }
  return out;
}

TEST(EgoShift, a_fast_pan_told_to_the_tracker_keeps_the_window_on_the_target) {
  // 30 px a frame, about a third of the 100 px window: told, the window moves
  // with the scene and stays on the target within a fHOG cell, never lost.
  const Pan told = pan_away(with_ego(true), 30.0, 8, true);
  EXPECT_LT(told.worst_error_px, 4.0);
  EXPECT_EQ(told.lost, 0);
  // Not told (or ego_shift off), the window waits where the target was.
  const Pan untold = pan_away(with_ego(true), 30.0, 8, false);
  const Pan off = pan_away(with_ego(false), 30.0, 8, true);
  EXPECT_GT(untold.mean_error_px, told.mean_error_px);
  EXPECT_GT(off.mean_error_px, told.mean_error_px);
  EXPECT_DOUBLE_EQ(off.mean_error_px, untold.mean_error_px);  // off: camera_moved is ignored
  RecordProperty("mean_error_told", std::to_string(told.mean_error_px));
  RecordProperty("mean_error_off", std::to_string(off.mean_error_px));
}

TEST(EgoShift, shifts_add_up_until_the_next_update_and_init_forgets_them) {
  // Two calls before one frame are one move of their sum; a shift told
  // before init() belongs to no frame of the new target.
  const cv::Mat scene = texture(cv::Size(600, 240), 31, 2.0);
  cv::Mat target = texture(cv::Size(40, 80), 32, 3.0);
  target += cv::Scalar(0, 40, 0);
  const cv::Mat composed = compose(scene, target, {300.0, 80.0, 40.0, 80.0});
  const auto view = [&](int offset) { return composed(cv::Rect(offset, 0, 320, 240)).clone(); };
  KcfTracker tracker(with_ego(true));
  tracker.camera_moved({500.0, 0.0});
  ASSERT_TRUE(tracker.init(view(140), {160.0, 80.0, 40.0, 80.0}));
  TrackResult r = tracker.update(view(140));
  EXPECT_LT(core::center_distance_px(r.box, {160.0, 80.0, 40.0, 80.0}), 2.0);
  tracker.camera_moved({-15.0, 0.0});
  tracker.camera_moved({-15.0, 0.0});
  r = tracker.update(view(170));
  EXPECT_LT(core::center_distance_px(r.box, {130.0, 80.0, 40.0, 80.0}), 4.0);
  EXPECT_FALSE(r.lost);
}

// Bolt (OTB) from f130, the long-term eval's event 1 of seed 1 replayed: a
// crop 384 px wide following him, then from f139 panning left 19 px a frame
// (0.03 of the width) until he is about to leave it. On main the box lagged
// the pan and its peak fell to 0.19 on every other frame (the memory frozen
// from those frames); told the pan, the window moves with him.
TEST(EgoShift, bolt_at_the_eval_pan_start_is_followed_nearer_and_answers_higher) {
  const std::string dir = std::string(FOLLOWD_DATA_DIR) + "/Bolt";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "needs " << dir;
  std::string error;
  auto seq = eval::load_sequence(dir, error);
  ASSERT_TRUE(seq.has_value()) << error;
  const int w = seq->frames.front().cols;
  const int h = seq->frames.front().rows;
  const int crop_w = static_cast<int>(std::lround(0.6 * w));
  const int speed = static_cast<int>(std::lround(0.03 * w));
  struct Run {
    double mean_error_px = 0.0;
    double mean_peak = 0.0;
  };
  const auto run = [&](bool ego) {
    KcfTracker tracker(with_ego(ego));
    const std::size_t first = 129;     // f130, 0-based
    const std::size_t pan_from = 139;  // f140: the crop's first step of the pan
    const auto follow = [&](std::size_t i) {
      return std::clamp(static_cast<int>(std::lround(seq->truth[i].center().x_px - 0.5 * crop_w)), 0,
                        w - crop_w);
    };
    int o = follow(first);
    const auto in_crop = [&](std::size_t i, int off) {
      const core::Box& b = seq->truth[i];
      return core::Box{b.x_px - off, b.y_px, b.w_px, b.h_px};
    };
    Run r;
    if (!tracker.init(seq->frames[first](cv::Rect(o, 0, crop_w, h)).clone(), in_crop(first, o))) return r;
    int n = 0;
    for (std::size_t i = first + 1; i < seq->frames.size(); ++i) {
      const int next = i < pan_from ? follow(i) : std::max(0, o - speed);
      const core::Box truth = in_crop(i, next);
      if (truth.right_px() > crop_w - 2.0) break;  // leaving the crop: the pan event's absence
      tracker.camera_moved({static_cast<double>(o - next), 0.0});
      o = next;
      const TrackResult t = tracker.update(seq->frames[i](cv::Rect(o, 0, crop_w, h)).clone());
      if (i < pan_from) continue;
      ++n;
      r.mean_error_px += core::center_distance_px(t.box, truth);
      r.mean_peak += t.peak;
    }
    if (n > 0) {
      r.mean_error_px /= n;
      r.mean_peak /= n;
    }
    return r;
  };
  const Run off = run(false);
  const Run on = run(true);
  EXPECT_LT(on.mean_error_px, off.mean_error_px);
  EXPECT_GT(on.mean_peak, off.mean_peak);
  RecordProperty("mean_error_off", std::to_string(off.mean_error_px));
  RecordProperty("mean_error_on", std::to_string(on.mean_error_px));
  RecordProperty("mean_peak_off", std::to_string(off.mean_peak));
  RecordProperty("mean_peak_on", std::to_string(on.mean_peak));
}

}  // namespace
}  // namespace followd::track
