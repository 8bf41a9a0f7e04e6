// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include "redetect/loss_detector.hpp"

namespace followd::redetect {
namespace {

const cv::Size kFrame{320, 240};
// Defaults: min_peak 0.1, min_psr 5, weak_frames 3, confident 0.3 / 7.
const track::TrackResult kStrong{{100, 60, 40, 100}, 0.6, 12.0, false};

track::TrackResult weak() { return {{100, 60, 40, 100}, 0.05, 3.0, false}; }

TEST(LossDetector, weak_response_for_weak_frames_in_a_row_declares_loss) {
  LossDetector d(LossParams{});
  ASSERT_FALSE(d.update(kStrong, kFrame).lost);
  EXPECT_FALSE(d.update(weak(), kFrame).lost);
  EXPECT_FALSE(d.update(weak(), kFrame).lost);
  const auto v = d.update(weak(), kFrame);  // third weak frame = weak_frames
  EXPECT_TRUE(v.lost);
  EXPECT_EQ(v.cause, LossCause::kWeakResponse);
}

TEST(LossDetector, a_strong_frame_resets_the_weak_run) {
  LossDetector d(LossParams{});
  EXPECT_FALSE(d.update(weak(), kFrame).lost);
  EXPECT_FALSE(d.update(weak(), kFrame).lost);
  EXPECT_FALSE(d.update(kStrong, kFrame).lost);
  EXPECT_FALSE(d.update(weak(), kFrame).lost);
  EXPECT_FALSE(d.update(weak(), kFrame).lost);
}

TEST(LossDetector, box_mostly_outside_the_image_is_lost) {
  LossDetector d(LossParams{});
  auto r = kStrong;
  r.box.x_px = -25.0;  // 15 of 40 px inside: 0.375 < min_inside 0.5
  const auto v = d.update(r, kFrame);
  EXPECT_TRUE(v.lost);
  EXPECT_EQ(v.cause, LossCause::kLeftImage);
}

TEST(LossDetector, box_touching_the_border_is_tracked_but_not_confident) {
  LossDetector d(LossParams{});
  auto r = kStrong;
  r.box.x_px = -10.0;  // 30 of 40 px inside
  const auto v = d.update(r, kFrame);
  EXPECT_FALSE(v.lost);
  EXPECT_FALSE(v.confident);
  LossDetector fresh(LossParams{});
  EXPECT_TRUE(fresh.update(kStrong, kFrame).confident);  // same response, fully inside
}

TEST(LossDetector, sudden_scale_jump_is_lost) {
  LossDetector d(LossParams{});
  ASSERT_FALSE(d.update(kStrong, kFrame).lost);
  auto r = kStrong;
  r.box.h_px = 140.0;  // +40 % > max_scale_jump 30 %
  const auto v = d.update(r, kFrame);
  EXPECT_TRUE(v.lost);
  EXPECT_EQ(v.cause, LossCause::kScaleJump);
}

TEST(LossDetector, sudden_position_jump_is_lost) {
  LossDetector d(LossParams{});
  ASSERT_FALSE(d.update(kStrong, kFrame).lost);
  auto r = kStrong;
  r.box.x_px += 120.0;  // 1.2 box heights > max_jump_heights 1.0
  const auto v = d.update(r, kFrame);
  EXPECT_TRUE(v.lost);
  EXPECT_EQ(v.cause, LossCause::kPositionJump);
}

// kStrong's box is 100 px tall; the heading is the image shift the robot's
// rotation causes (CCW positive: the scene moves right).
TEST(LossDetector, a_jump_against_the_robots_rotation_is_lost_when_the_heading_is_known) {
  // The scene shifts 20 px right while the box jumps 60 px left (a tracker
  // leaving the target for a neighbour as the camera turns): 0.6 heights in
  // the image, under max_jump_heights 1.0, but 0.8 in the scene.
  auto jumped = kStrong;
  jumped.box.x_px -= 60.0;
  LossDetector video(LossParams{});
  ASSERT_FALSE(video.update(kStrong, kFrame).lost);
  EXPECT_FALSE(video.update(jumped, kFrame).lost);  // no heading: only the image bound
  LossDetector robot(LossParams{});
  ASSERT_FALSE(robot.update(kStrong, kFrame, 100.0).lost);
  const auto v = robot.update(jumped, kFrame, 120.0);
  EXPECT_TRUE(v.lost);
  EXPECT_EQ(v.cause, LossCause::kPositionJump);
}

TEST(LossDetector, a_box_carried_by_the_robots_rotation_is_no_jump) {
  // 80 px right in the image: the rotation's shift (the target still in the
  // scene) is kept; the same move with the heading still is a jump.
  auto carried = kStrong;
  carried.box.x_px += 80.0;
  LossDetector turning(LossParams{});
  ASSERT_FALSE(turning.update(kStrong, kFrame, 0.0).lost);
  EXPECT_FALSE(turning.update(carried, kFrame, 80.0).lost);
  LossDetector still(LossParams{});
  ASSERT_FALSE(still.update(kStrong, kFrame, 0.0).lost);
  EXPECT_EQ(still.update(carried, kFrame, 0.0).cause, LossCause::kPositionJump);
  // Held in the image while the heading moves 80 px: a target the robot
  // turns with, not a jump.
  LossDetector following(LossParams{});
  ASSERT_FALSE(following.update(kStrong, kFrame, 0.0).lost);
  EXPECT_FALSE(following.update(kStrong, kFrame, 80.0).lost);
  LossParams off;
  off.max_scene_jump_heights = 0.0;
  LossDetector unbounded(off);
  ASSERT_FALSE(unbounded.update(kStrong, kFrame, 0.0).lost);
  EXPECT_FALSE(unbounded.update(carried, kFrame, 0.0).lost);
}

TEST(LossDetector, tracker_lost_flag_counts_as_a_weak_frame) {
  LossDetector d(LossParams{});
  auto r = kStrong;
  r.lost = true;  // strong numbers, but the tracker doubts this frame
  EXPECT_FALSE(d.update(r, kFrame).lost);
  EXPECT_FALSE(d.update(r, kFrame).lost);
  EXPECT_EQ(d.update(r, kFrame).cause, LossCause::kWeakResponse);
}

TEST(LossDetector, tracker_lost_flag_alone_is_ignored_when_not_counted) {
  LossParams p;
  p.count_tracker_flag = false;
  LossDetector d(p);
  auto r = kStrong;
  r.lost = true;
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(d.update(r, kFrame).lost);
}

TEST(LossDetector, unusable_box_or_numbers_are_lost_at_once) {
  LossDetector d(LossParams{});
  auto r = kStrong;
  r.peak = std::nan("");
  EXPECT_EQ(d.update(r, kFrame).cause, LossCause::kTrackerLost);
  r = kStrong;
  r.box.w_px = 0.0;
  EXPECT_EQ(d.update(r, kFrame).cause, LossCause::kTrackerLost);
}

/// Feeds `n` frames of peak 0.6 / PSR 12: after the warm-up the levels
/// converge to exactly these values (every frame is the same).
void learn_levels(LossDetector& d, int n) {
  for (int i = 0; i < n; ++i) ASSERT_FALSE(d.update(kStrong, kFrame).lost);
}

TEST(LossDetector, response_far_below_the_learnt_level_is_weak_though_above_the_floors) {
  LossDetector d(LossParams{});
  learn_levels(d, 40);
  EXPECT_NEAR(d.peak_level(), 0.6, 1e-9);
  // A filter that slid onto the background: peak 0.3, PSR 6 is above the
  // absolute floors (0.1, 5) but below relative_weak 0.6 x the levels
  // (0.36, 7.2): three such frames declare the loss.
  const track::TrackResult drift{{100, 60, 40, 100}, 0.3, 6.0, false};
  EXPECT_FALSE(d.update(drift, kFrame).lost);
  EXPECT_FALSE(d.update(drift, kFrame).lost);
  const auto v = d.update(drift, kFrame);
  EXPECT_TRUE(v.lost);
  EXPECT_EQ(v.cause, LossCause::kWeakResponse);
}

TEST(LossDetector, psr_dip_with_the_peak_holding_is_not_weak) {
  LossDetector d(LossParams{});
  learn_levels(d, 40);
  // Something next to the target raises the side-lobes: PSR 6 is below
  // relative_weak 0.6 x 12 = 7.2, but the peak 0.5 stays above 0.6 x 0.6
  // = 0.36. Relative weakness needs both down: no loss however long it lasts.
  const track::TrackResult clutter{{100, 60, 40, 100}, 0.5, 6.0, false};
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(d.update(clutter, kFrame).lost) << "frame " << i;
  // And the peak alone down with a sharp PSR (0.3, PSR 10 >= 7.2) neither.
  const track::TrackResult dim{{100, 60, 40, 100}, 0.3, 10.0, false};
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(d.update(dim, kFrame).lost) << "frame " << i;
}

TEST(LossDetector, middling_frames_between_weak_ones_do_not_end_the_weak_run) {
  LossDetector d(LossParams{});
  learn_levels(d, 40);
  // 0.42 / 8.4 is not weak (>= 0.6 x levels) but below relative_recover 0.8
  // x levels (0.48, 9.6): it neither ends nor extends the run.
  const track::TrackResult middling{{100, 60, 40, 100}, 0.42, 8.4, false};
  EXPECT_FALSE(d.update(weak(), kFrame).lost);
  EXPECT_FALSE(d.update(middling, kFrame).lost);
  EXPECT_FALSE(d.update(weak(), kFrame).lost);
  EXPECT_FALSE(d.update(middling, kFrame).lost);
  EXPECT_TRUE(d.update(weak(), kFrame).lost);  // the third weak frame of the run
}

TEST(LossDetector, restart_keeps_the_learnt_levels_reset_forgets_them) {
  LossDetector d(LossParams{});
  learn_levels(d, 40);
  d.restart();
  EXPECT_NEAR(d.peak_level(), 0.6, 1e-9);
  d.reset();
  EXPECT_EQ(d.peak_level(), 0.0);
}

TEST(LossDetector, no_relative_weakness_during_the_warm_up) {
  LossDetector d(LossParams{});
  // A fresh model's first answers overshoot: 5 frames at 0.9, then 0.3.
  // Levels are not learnt in the first warmup_frames (10) frames, so the
  // drop from 0.9 to 0.3 is not judged against 0.9.
  const track::TrackResult fresh{{100, 60, 40, 100}, 0.9, 30.0, false};
  const track::TrackResult steady{{100, 60, 40, 100}, 0.3, 10.0, false};
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(d.update(fresh, kFrame).lost);
  for (int i = 0; i < 20; ++i) EXPECT_FALSE(d.update(steady, kFrame).lost) << "frame " << i;
}

}  // namespace
}  // namespace followd::redetect
