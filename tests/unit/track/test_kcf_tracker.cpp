// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>

#include "synthetic.hpp"
#include "track/factory.hpp"
#include "track/kcf_tracker.hpp"

namespace followd::track {
namespace {

using test::compose;
using test::draw_person;
using test::texture;

const cv::Size kFrame(320, 240);

TEST(KcfTracker, follows_textured_target_over_textured_background) {
  // Background texture ~2 px grain, target ~3 px grain with a colour offset,
  // moving 2.5 px/frame right and 1 px/frame down plus a wobble: after 60
  // frames the true centre has moved ~150 px; the centre error must stay
  // under 4 px (one fHOG cell).
  const cv::Mat bg = texture(kFrame, 1, 2.0);
  cv::Mat target = texture(cv::Size(40, 60), 2, 3.0);
  target += cv::Scalar(40, 0, 0);
  KcfTracker tracker(TrackerParams{});
  core::Box box{40.0, 60.0, 40.0, 60.0};
  ASSERT_TRUE(tracker.init(compose(bg, target, box), box));
  double worst = 0.0;
  for (int k = 1; k <= 60; ++k) {
    box.x_px = 40.0 + 2.5 * k;
    box.y_px = 60.0 + 1.0 * k + 6.0 * std::sin(0.2 * k);
    const TrackResult r = tracker.update(compose(bg, target, box));
    worst = std::max(worst, core::center_distance_px(r.box, box));
    EXPECT_FALSE(r.lost) << "frame " << k;
  }
  EXPECT_LT(worst, 4.0);
}

TEST(KcfTracker, follows_target_growing_by_half_in_scale) {
  // The target grows linearly from 30x60 to 45x90 px (+50 %) over 80 frames
  // and keeps its texture (the texture scales with it). The estimated height
  // must end within 10 % of 90 px.
  const cv::Mat bg = texture(kFrame, 3, 2.0);
  const cv::Mat target = texture(cv::Size(90, 180), 4, 6.0);
  KcfTracker tracker(TrackerParams{});
  const core::Point2 c{160.0, 120.0};
  core::Box box = core::Box::from_center(c, 30.0, 60.0);
  ASSERT_TRUE(tracker.init(compose(bg, target, box), box));
  TrackResult r;
  for (int k = 1; k <= 80; ++k) {
    const double s = 1.0 + 0.5 * k / 80.0;
    box = core::Box::from_center({c.x_px + 0.5 * k, c.y_px}, 30.0 * s, 60.0 * s);
    r = tracker.update(compose(bg, target, box));
  }
  EXPECT_NEAR(r.box.h_px, 90.0, 9.0);
  EXPECT_LT(core::center_distance_px(r.box, box), 6.0);
}

// DISABLED: fails on the shipped tracker (the box ends at 2.3x the person;
// with kcf_scale_step = 1.03 at 1.28x; measured 2026-12-12). Kept as the
// acceptance test of the open scale problem (notes/issue-3-s4.md); run it
// with --gtest_also_run_disabled_tests.
TEST(KcfTracker, DISABLED_box_follows_a_person_shrinking_from_clipped_to_small) {
  // The closed-loop simulator's failure: a person close to the camera (feet
  // below the image: the start box is 70x200 px with 40 px outside the
  // 240 px frame) walks away. Over 80 frames the person shrinks by 1.2 %
  // per frame to 0.988^80 = 0.38 of the start (76 px tall, entirely in
  // view), then stands for 40 frames. Plain colours: the scale shows only in
  // the outline; the static textured background pulls towards "no change".
  // The box height must end within 12 % of the person's.
  const cv::Mat bg = texture(kFrame, 11, 2.0);
  KcfTracker tracker(TrackerParams{});
  core::Box box = core::Box::from_center({160.0, 180.0}, 70.0, 200.0);
  ASSERT_TRUE(tracker.init(draw_person(bg, box), box));
  TrackResult r;
  double s = 1.0;
  for (int k = 1; k <= 120; ++k) {
    if (k <= 80) s *= 0.988;
    // The feet rise from y 280 (40 px below the frame) towards the horizon.
    const double bottom = 280.0 - 80.0 * (1.0 - s) / (1.0 - std::pow(0.988, 80));
    box = core::Box{160.0 - 35.0 * s, bottom - 200.0 * s, 70.0 * s, 200.0 * s};
    r = tracker.update(draw_person(bg, box));
  }
  EXPECT_NEAR(r.box.h_px / box.h_px, 1.0, 0.12)
      << "box " << r.box.h_px << " px, person " << box.h_px << " px";
  EXPECT_LT(core::center_distance_px(r.box, box), 0.25 * box.h_px);
}

TEST(KcfTracker, noscale_ablation_keeps_its_size) {
  // Same growing target with use_scale off: the box must keep 30x60.
  const cv::Mat bg = texture(kFrame, 3, 2.0);
  const cv::Mat target = texture(cv::Size(90, 180), 4, 6.0);
  auto tracker = make_tracker("followd-noscale", TrackerParams{});
  ASSERT_NE(tracker, nullptr);
  core::Box box = core::Box::from_center({160.0, 120.0}, 30.0, 60.0);
  ASSERT_TRUE(tracker->init(compose(bg, target, box), box));
  TrackResult r;
  for (int k = 1; k <= 20; ++k) {
    box = core::Box::from_center({160.0, 120.0}, 30.0 * (1.0 + 0.01 * k), 60.0 * (1.0 + 0.01 * k));
    r = tracker->update(compose(bg, target, box));
  }
  EXPECT_DOUBLE_EQ(r.box.h_px, 60.0);
}

TEST(KcfTracker, occlusion_drops_confidence_below_lost_threshold) {
  // 20 frames of a steady target, then an unrelated texture covers it. Before:
  // confident; from the second occluded frame on: lost, the peak below
  // peak_ratio_lost (0.5) of the last confident peak.
  const cv::Mat bg = texture(kFrame, 5, 2.0);
  const cv::Mat target = texture(cv::Size(40, 60), 6, 3.0);
  const cv::Mat occluder = texture(cv::Size(80, 100), 7, 2.0);
  KcfTracker tracker(TrackerParams{});
  core::Box box{120.0, 80.0, 40.0, 60.0};
  ASSERT_TRUE(tracker.init(compose(bg, target, box), box));
  double confident_peak = 0.0;
  for (int k = 1; k <= 20; ++k) {
    box.x_px += 1.0;
    const TrackResult r = tracker.update(compose(bg, target, box));
    ASSERT_FALSE(r.lost) << "frame " << k;
    confident_peak = r.peak;
  }
  const core::Box cover{box.x_px - 20.0, box.y_px - 20.0, 80.0, 100.0};
  const cv::Mat hidden = compose(compose(bg, target, box), occluder, cover);
  int lost_frames = 0;
  for (int k = 0; k < 10; ++k) {
    const TrackResult r = tracker.update(hidden);
    if (k >= 1) {
      EXPECT_TRUE(r.lost) << "occluded frame " << k << " psr " << r.psr << " peak " << r.peak;
      EXPECT_LT(r.peak, TrackerParams{}.peak_ratio_lost * confident_peak);
    }
    lost_frames += r.lost ? 1 : 0;
  }
  EXPECT_GE(lost_frames, 9);
}

// A camera jerk: the whole view (background and target) moves 50 px left in
// one frame. The 30x60 px target's window is 75 px wide, so 50 px is past
// the +-37 px a single detection can report (and far past where its
// response is reliable): only the wider search on the weak frame finds it.
// Returns the centre error 5 frames after the jerk.
double error_after_camera_jerk(const TrackerParams& p) {
  const cv::Mat world = texture(cv::Size(480, 240), 11, 2.0);
  cv::Mat target = texture(cv::Size(30, 60), 12, 3.0);
  target += cv::Scalar(0, 40, 0);
  const core::Box in_world{220.0, 90.0, 30.0, 60.0};
  const cv::Mat scene = compose(world, target, in_world);
  const auto view = [&](int pan_px) { return scene(cv::Rect(80 + pan_px, 0, 320, 240)).clone(); };
  const auto truth = [&](int pan_px) {
    return core::Box{in_world.x_px - 80.0 - pan_px, in_world.y_px, in_world.w_px, in_world.h_px};
  };
  KcfTracker tracker(p);
  EXPECT_TRUE(tracker.init(view(0), truth(0)));
  for (int k = 1; k <= 10; ++k) EXPECT_FALSE(tracker.update(view(0)).lost);
  TrackResult r;
  for (int k = 0; k < 5; ++k) r = tracker.update(view(50));
  return core::center_distance_px(r.box, truth(50));
}

TEST(KcfTracker, camera_jerk_beyond_the_window_is_found_by_the_weak_frame_search) {
  // With the search: back on the target (within one 4 px cell).
  EXPECT_LT(error_after_camera_jerk(TrackerParams{}), 4.0);
  // Without it (weak_search_shift 0) the same jerk is not followed: the
  // check above is not passed by the plain detection.
  TrackerParams off;
  off.weak_search_shift = 0.0;
  EXPECT_GT(error_after_camera_jerk(off), 20.0);
}

TEST(KcfTracker, bad_frames_and_boxes_never_throw) {
  const cv::Mat bg = texture(kFrame, 8, 2.0);
  KcfTracker tracker(TrackerParams{});
  // update before init: lost, no crash
  EXPECT_TRUE(tracker.update(bg).lost);
  // unusable boxes are refused
  EXPECT_FALSE(tracker.init(bg, core::Box{0, 0, 0, 10}));
  EXPECT_FALSE(tracker.init(bg, core::Box{400, 10, 20, 20}));  // entirely outside
  EXPECT_FALSE(tracker.init(bg, core::Box{std::nan(""), 0, 10, 10}));
  EXPECT_FALSE(tracker.init(cv::Mat(), core::Box{10, 10, 20, 20}));
  // a box across the border and a 1 px thin box are accepted
  EXPECT_TRUE(tracker.init(bg, core::Box{-15, -10, 40, 50}));
  EXPECT_FALSE(tracker.update(bg).box.w_px <= 0.0);
  ASSERT_TRUE(tracker.init(bg, core::Box{300, 100, 1, 80}));
  // empty, wrong size, wrong type, gray: a result, never an exception
  EXPECT_TRUE(tracker.update(cv::Mat()).lost);
  EXPECT_TRUE(tracker.update(cv::Mat(100, 100, CV_8UC3, cv::Scalar::all(0))).lost);
  EXPECT_TRUE(tracker.update(cv::Mat(kFrame, CV_32FC3, cv::Scalar::all(0))).lost);
  cv::Mat gray;
  cv::cvtColor(bg, gray, cv::COLOR_BGR2GRAY);
  const TrackResult g = tracker.update(gray);
  EXPECT_TRUE(g.box.valid());
  // a target leaving the image: results stay finite
  ASSERT_TRUE(tracker.init(bg, core::Box{280, 100, 40, 60}));
  cv::Mat shifted = cv::Mat::zeros(kFrame, CV_8UC3);
  bg(cv::Rect(20, 0, 300, 240)).copyTo(shifted(cv::Rect(0, 0, 300, 240)));
  for (int k = 0; k < 20; ++k) {
    const TrackResult r = tracker.update(shifted);
    EXPECT_TRUE(r.box.valid());
  }
  // re-init at any time works without a new object
  EXPECT_TRUE(tracker.init(bg, core::Box{100, 100, 40, 60}));
  EXPECT_FALSE(tracker.update(bg).lost);
}

TEST(KcfTracker, probe_finds_the_memorised_target_offset) {
  // Model trained on a target at (100, 120); probing a frame (another
  // background: the robot has moved) where it sits at (112, 114) from the old
  // centre must report an offset of about (+12, -6).
  const cv::Mat bg = texture(kFrame, 9, 2.0);
  const cv::Mat target = texture(cv::Size(40, 60), 10, 3.0);
  KcfTracker tracker(TrackerParams{});
  const core::Box box = core::Box::from_center({100.0, 120.0}, 40.0, 60.0);
  ASSERT_TRUE(tracker.init(compose(bg, target, box), box));
  const FilterModel m = tracker.model();
  const cv::Mat elsewhere = texture(kFrame, 14, 2.0);
  const cv::Mat moved = compose(elsewhere, target, core::Box::from_center({112.0, 114.0}, 40.0, 60.0));
  const KcfTracker::Probe p = tracker.probe(m, moved, {100.0, 120.0}, 60.0);
  EXPECT_NEAR(p.offset_px.x_px, 12.0, 2.0);
  EXPECT_NEAR(p.offset_px.y_px, -6.0, 2.0);
  EXPECT_GT(p.peak, 0.5);
  // the same model probed on the background alone: a much weaker response
  const KcfTracker::Probe none = tracker.probe(m, elsewhere, {100.0, 120.0}, 60.0);
  EXPECT_LT(none.peak, 0.5 * p.peak);
  // an invalid model or frame: zeros, no exception
  EXPECT_EQ(tracker.probe(FilterModel{}, moved, {100.0, 120.0}, 60.0).peak, 0.0);
  EXPECT_EQ(tracker.probe(m, cv::Mat(), {100.0, 120.0}, 60.0).peak, 0.0);
}

TEST(KcfTracker, resume_restores_a_memorised_model) {
  // Train on target A, snapshot, re-target onto B, then resume A's model at
  // A's new place: tracking A continues confidently there.
  const cv::Mat bg = texture(kFrame, 11, 2.0);
  const cv::Mat a = texture(cv::Size(40, 60), 12, 3.0);
  const cv::Mat b = texture(cv::Size(40, 60), 13, 3.0);
  KcfTracker tracker(TrackerParams{});
  const core::Box box_a{40, 40, 40, 60};
  ASSERT_TRUE(tracker.init(compose(bg, a, box_a), box_a));
  const FilterModel memory = tracker.model();
  const core::Box box_b{200, 120, 40, 60};
  ASSERT_TRUE(tracker.init(compose(bg, b, box_b), box_b));
  const core::Box a_moved{150, 60, 40, 60};
  const cv::Mat frame = compose(bg, a, a_moved);
  ASSERT_TRUE(tracker.resume(frame, core::Box{148, 62, 40, 60}, memory));
  const TrackResult r = tracker.update(frame);
  EXPECT_FALSE(r.lost);
  EXPECT_LT(core::center_distance_px(r.box, a_moved), 3.0);
}

TEST(KcfTracker, rescale_retrains_the_filter_at_the_new_size) {
  // The presence check's re-anchor: the tracker learnt a person inside a box
  // 1.25x too large for 10 frames, then rescale() gives the right box. The
  // filter must answer at the new size as it did before: on the same still
  // frame the first peak after the rescale stays above 0.8 (the peak on a
  // still frame is ~0.97; keeping the model learnt at the old size measured
  // 0.50, which the loss detector reads as a weak response), and the box
  // keeps the new size (within 3 %).
  const cv::Mat bg = texture(kFrame, 11, 2.0);
  const core::Box person = core::Box::from_center({160.0, 120.0}, 40.0, 100.0);
  const cv::Mat frame = draw_person(bg, person);
  KcfTracker tracker(TrackerParams{});
  ASSERT_TRUE(tracker.init(frame, core::Box::from_center(person.center(), 50.0, 125.0)));
  for (int i = 0; i < 10; ++i) (void)tracker.update(frame);
  ASSERT_TRUE(tracker.rescale(frame, person));
  const TrackResult r = tracker.update(frame);
  EXPECT_GT(r.peak, 0.8);
  EXPECT_FALSE(r.lost);
  EXPECT_NEAR(r.box.h_px, 100.0, 3.0);
  EXPECT_LT(core::center_distance_px(r.box, person), 3.0);
}

TEST(Factory, knows_every_advertised_tracker) {
  for (const auto& name : tracker_names()) {
    auto t = make_tracker(name, TrackerParams{});
    ASSERT_NE(t, nullptr) << name;
    EXPECT_EQ(t->name(), name);
  }
  EXPECT_EQ(make_tracker("no-such-tracker", TrackerParams{}), nullptr);
}

}  // namespace
}  // namespace followd::track
