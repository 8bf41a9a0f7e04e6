// SPDX-License-Identifier: Apache-2.0
// The tracker's motion prediction (tracker.motion_gain): the search window
// centred where a steadily moving target will be, not where it was.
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

TrackerParams with_motion(double gain) {
  TrackerParams p;
  p.motion_gain = gain;
  return p;
}

struct FastFrames {
  int frames = 0;
  double mean_peak = 0.0;
  double mean_error_px = 0.0;
};

// Tracks the whole sequence from its first truth; figures over the frames
// where the true centre moved at least `fast_px` since the previous frame.
FastFrames track_fast_frames(const eval::Sequence& seq, const TrackerParams& p, double fast_px) {
  KcfTracker tracker(p);
  FastFrames f;
  if (!tracker.init(seq.frames.front(), seq.truth.front())) return f;
  for (std::size_t i = 1; i < seq.frames.size(); ++i) {
    const TrackResult r = tracker.update(seq.frames[i]);
    if (core::center_distance_px(seq.truth[i], seq.truth[i - 1]) < fast_px) continue;
    ++f.frames;
    f.mean_peak += r.peak;
    f.mean_error_px += core::center_distance_px(r.box, seq.truth[i]);
  }
  if (f.frames > 0) {
    f.mean_peak /= f.frames;
    f.mean_error_px /= f.frames;
  }
  return f;
}

TEST(MotionPrediction, surfer_riding_fast_is_sampled_nearer_and_answers_higher) {
  // Surfer (OTB) rides up and down the wave ~10 px a frame in a ~30x40 px
  // box, turning every ~15 frames. On the frames where the truth moves at
  // least 8 px, the window at the predicted centre leaves the box nearer the
  // truth and the response higher than the window at the last centre (the
  // long-term eval lost him at f123 on that drop of the peak, a loss judge's
  // relative floor).
  const std::string dir = std::string(FOLLOWD_DATA_DIR) + "/Surfer";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "needs " << dir;
  std::string error;
  auto seq = eval::load_sequence(dir, error);
  ASSERT_TRUE(seq.has_value()) << error;
  const FastFrames off = track_fast_frames(*seq, with_motion(0.0), 8.0);
  const FastFrames on = track_fast_frames(*seq, with_motion(0.75), 8.0);
  ASSERT_GT(off.frames, 50);
  EXPECT_GT(on.mean_peak, off.mean_peak);
  EXPECT_LT(on.mean_error_px, off.mean_error_px);
  RecordProperty("mean_peak_off", std::to_string(off.mean_peak));
  RecordProperty("mean_peak_on", std::to_string(on.mean_peak));
}

// A textured target riding down `speed` px a frame for 20 frames, standing
// for 10, then riding back up for 20; returns the worst centre error and
// counts the frames the tracker reports lost.
double ride_stop_reverse(const TrackerParams& p, double speed, int& lost) {
  const cv::Size frame(200, 480);
  const cv::Mat bg = texture(frame, 11, 2.0);
  cv::Mat target = texture(cv::Size(30, 40), 12, 3.0);
  target += cv::Scalar(0, 40, 0);
  KcfTracker tracker(p);
  core::Box box{85.0, 40.0, 30.0, 40.0};
  lost = 0;
  if (!tracker.init(compose(bg, target, box), box)) return 1e9;
  double worst = 0.0;
  for (int k = 1; k <= 50; ++k) {
    box.y_px += k <= 20 ? speed : (k <= 30 ? 0.0 : -speed);
    const TrackResult r = tracker.update(compose(bg, target, box));
    worst = std::max(worst, core::center_distance_px(r.box, box));
    if (r.lost) ++lost;
  }
  return worst;
}

TEST(MotionPrediction, a_stop_and_a_reversal_do_not_throw_the_window_off) {
  // The prediction overshoots for a frame when the target stops or turns
  // back; damped (gain < 1) and capped by the window it stays on it, within
  // two fHOG cells, never lost.
  int lost = 0;
  EXPECT_LT(ride_stop_reverse(with_motion(0.75), 8.0, lost), 8.0);
  EXPECT_EQ(lost, 0);
  // Off, the same ride is followed too (the check is about the overshoot,
  // not a target only the prediction keeps).
  EXPECT_LT(ride_stop_reverse(with_motion(0.0), 8.0, lost), 8.0);
  EXPECT_EQ(lost, 0);
}

}  // namespace
}  // namespace followd::track
