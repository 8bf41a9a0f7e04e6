// SPDX-License-Identifier: Apache-2.0
// Scenario tests on synthetic frames: textured figures on a noise background,
// an NCC template tracker standing in for the correlation filter and an oracle
// people detector (the rules, not the detector, are under test here).
#include <gtest/gtest.h>

#include <chrono>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "fakes.hpp"
#include "hal/sim/stepped_clock.hpp"
#include "redetect/fixed_cost_model.hpp"
#include "redetect/kcf_appearance.hpp"
#include "redetect/redetector.hpp"
#include "track/kcf_tracker.hpp"

namespace followd::redetect {
namespace {

using testing::Figure;
using testing::ncc_params;
using testing::NccTracker;
using testing::OracleDetector;
using testing::Scene;
using testing::textured_figure;

constexpr double kFps = 30.0;

/// Tracks `target` walking left at 5 px/frame until `rd` declares it lost;
/// returns the frames it took (-1: never).
int walk_until_lost(const Scene& scene, Figure& target, NccTracker& tracker, Redetector& rd) {
  const cv::Mat first = scene.render({target});
  EXPECT_TRUE(tracker.init(first, target.box()));
  rd.start(first, target.box());
  for (int i = 1; i < 100; ++i) {
    target.center.x_px -= 5.0;
    const cv::Mat frame = scene.render({target});
    if (rd.on_tracking(frame, tracker.update(frame)).lost) return i;
  }
  return -1;
}

class RedetectorScenario : public ::testing::Test {
 protected:
  Scene scene{320, 240, 3};
  Figure target{textured_figure(40, 100, 11), {160, 120}};
  Figure stranger{textured_figure(40, 100, 22), {30, 120}};
  NccTracker tracker;
  OracleDetector detector;
  RedetectParams params = ncc_params();
  Redetector rd{params, detector, tracker};

  /// Tracks the target walking left at 5 px/frame until the re-detector
  /// declares it lost; returns the frames it took.
  int walk_out_left() { return walk_until_lost(scene, target, tracker, rd); }
};

TEST_F(RedetectorScenario, person_leaving_on_the_left_is_lost_and_searched_on_the_left) {
  const int frames = walk_out_left();
  // Starts at x = 160 and is 40 px wide: the box is less than half inside
  // once the centre passes x = 0, i.e. after about 32 frames.
  ASSERT_GT(frames, 0);
  EXPECT_LE(frames, 34);
  EXPECT_TRUE(rd.lost());
  EXPECT_EQ(rd.search_side(), core::Side::kLeft);
  EXPECT_GT(tracker.stores, 1);  // confident frames entered the memory
}

TEST_F(RedetectorScenario, a_different_person_where_the_target_left_is_not_acquired) {
  ASSERT_GT(walk_out_left(), 0);
  detector.visible = {stranger};
  const cv::Mat frame = scene.render({stranger});
  double best_seen = 0.0;
  for (int i = 0; i < 60; ++i) {
    EXPECT_FALSE(rd.search(frame, i / kFps).has_value()) << "frame " << i;
    best_seen = std::max(best_seen, rd.last_pass().best_peak);
  }
  // The stranger was a candidate every pass (oracle detector) and was
  // rejected on its response, not overlooked.
  EXPECT_GT(detector.calls, 0);
  EXPECT_LT(best_seen, params.rules.accept_threshold);
  EXPECT_EQ(tracker.resumes, 0);
  EXPECT_TRUE(rd.lost());
}

/// The target (or two of it: look-alikes) back in view, the people detector
/// blind, on a budget that holds one probe of the row per pass: each twin is
/// probed alone in its pass. Returns whether one was adopted within 30 passes.
bool adopts_on_a_one_probe_budget(bool twins) {
  Scene scene{320, 240, 3};
  Figure target{textured_figure(40, 100, 11), {160, 120}};
  RedetectParams params = ncc_params();
  params.detector.budget_ms = 0.01;
  testing::Rig rig{params};
  rig.rd.set_cost_model(nullptr);  // the clock: no probe fits the budget but the one every pass makes
  EXPECT_GT(walk_until_lost(scene, target, rig.tracker, rig.rd), 0);
  const Figure a{target.texture, {40.0, 120.0}};
  const Figure b{target.texture, {150.0, 120.0}};  // farther than a person walks in rule 2's 0.3 s
  const cv::Mat frame = twins ? scene.render({a, b}) : scene.render({a});
  for (int i = 0; i < 30; ++i) {
    if (rig.rd.search(frame, 0.2 + i / kFps)) return true;
  }
  return false;
}

TEST(RedetectorRule2, look_alikes_probed_in_separate_passes_are_not_adopted) {
  // Rule 2 is over every candidate of the gate: a candidate is confirmed
  // only after the row has swept the gate again, and it must beat every
  // response of the last unique_window_s, so the twin probed in another
  // pass counts.
  EXPECT_FALSE(adopts_on_a_one_probe_budget(true));
}

TEST(RedetectorRule2, target_alone_is_adopted_on_the_same_one_probe_budget) {
  // Control: without the twin the same search does re-acquire (the refusal
  // above is rule 2's, not the budget's).
  EXPECT_TRUE(adopts_on_a_one_probe_budget(false));
}

/// The target's texture in grey: the same luminance pattern (the NCC fake,
/// like the filter's gradient features, cannot tell them apart), other colours.
Figure in_other_clothes(const Figure& f, core::Point2 at) {
  cv::Mat grey;
  cv::cvtColor(f.texture, grey, cv::COLOR_BGR2GRAY);
  Figure other{cv::Mat(), at};
  cv::cvtColor(grey, other.texture, cv::COLOR_GRAY2BGR);
  return other;
}

TEST_F(RedetectorScenario, look_alike_in_other_clothes_is_not_acquired_on_its_colour) {
  ASSERT_GT(walk_out_left(), 0);
  const Figure impostor = in_other_clothes(target, {25.0, 120.0});
  detector.visible = {impostor};
  const cv::Mat frame = scene.render({impostor});
  for (int i = 0; i < 30; ++i) EXPECT_FALSE(rd.search(frame, 0.2 + i / kFps).has_value()) << "pass " << i;
  EXPECT_EQ(tracker.resumes, 0);
  // It passed every other rule: its colour similarity was measured (rule 3
  // in colour is only reached by a candidate that passed the others) and
  // fell short of colour_relative x the target's own level.
  EXPECT_GT(rd.last_pass().colour_level, 0.0);
  EXPECT_LT(rd.last_pass().colour, params.rules.colour_relative * rd.last_pass().colour_level);
}

TEST_F(RedetectorScenario, look_alike_in_other_clothes_is_acquired_without_the_colour_rule) {
  // Control for the test above: the same scene with colour_relative = 0.
  params.rules.colour_relative = 0.0;
  Redetector no_colour{params, detector, tracker};
  ASSERT_GT(walk_until_lost(scene, target, tracker, no_colour), 0);
  const Figure impostor = in_other_clothes(target, {25.0, 120.0});
  detector.visible = {impostor};
  const cv::Mat frame = scene.render({impostor});
  std::optional<core::Box> found;
  for (int i = 0; i < 30 && !found; ++i) found = no_colour.search(frame, 0.2 + i / kFps);
  EXPECT_TRUE(found.has_value());
}

TEST_F(RedetectorScenario, look_alike_right_after_the_start_is_not_adopted_without_learnt_levels) {
  // Lost 3 frames after the start: one snapshot so far (the next is taken
  // after snapshot_every 5 confident frames), so neither the reference's
  // level nor the memory's colour level is learnt, and the early levels
  // (the first frames' peak and PSR, the colour similarity to the start)
  // stand in. An impostor with the target's luminance (NCC ~1, above
  // accept_threshold) in other clothes would pass the absolute floor alone;
  // it must not be adopted.
  const cv::Mat first = scene.render({target});
  ASSERT_TRUE(tracker.init(first, target.box()));
  rd.start(first, target.box());
  for (int i = 0; i < 3; ++i) ASSERT_FALSE(rd.on_tracking(first, tracker.update(first)).lost);
  rd.declare_lost(first.size());
  ASSERT_EQ(rd.memory().colour_level(), 0.0);
  const Figure impostor = in_other_clothes(target, {target.center.x_px + 30.0, 120.0});
  detector.visible = {impostor};
  const cv::Mat frame = scene.render({impostor});
  for (int i = 0; i < 30; ++i) EXPECT_FALSE(rd.search(frame, 0.2 + i / kFps).has_value()) << "pass " << i;
  EXPECT_GE(rd.last_pass().best_peak, params.rules.accept_threshold);  // it did answer like the target
  EXPECT_EQ(tracker.resumes, 0);
}

/// The target is lost 3 frames after the start (one snapshot, no learnt
/// levels) and stands 30 px right of where it was; returns whether 30
/// passes re-acquire it within 20 px, with rules.early_levels = `early`.
bool reacquired_right_after_the_start(bool early) {
  Scene scene{320, 240, 3};
  Figure target{testing::dressed_figure(40, 100, 11, {40, 40, 200}, {200, 60, 40}), {160, 120}};
  RedetectParams params = ncc_params();
  params.rules.early_levels = early;
  testing::Rig rig{params};
  const cv::Mat first = scene.render({target});
  EXPECT_TRUE(rig.start(first, target.box()));
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(rig.track(first).lost);
  rig.rd.declare_lost(first.size());
  target.center.x_px += 30.0;
  rig.detector.visible = {target};
  const cv::Mat frame = scene.render({target});
  for (int i = 0; i < 30; ++i) {
    if (const auto found = rig.rd.search(frame, 0.2 + i / kFps)) {
      return core::center_distance_px(*found, target.box()) <= 20.0;
    }
  }
  return false;
}

TEST(RedetectorEarlyLevels, target_lost_right_after_the_start_is_reacquired_on_the_first_frames_levels) {
  // Without learnt levels nothing can be verified and nothing is adopted;
  // with the early levels the target (NCC ~1 against the first frames'
  // ~1, its own colours) passes the strict rule.
  EXPECT_FALSE(reacquired_right_after_the_start(false));
  EXPECT_TRUE(reacquired_right_after_the_start(true));
}

TEST_F(RedetectorScenario, a_jump_against_the_robots_turn_is_a_loss_only_with_odometry) {
  // The robot turns left (the scene shifts 20 px right) while the box jumps
  // 60 px left, 0.6 of its 100 px height: with the odometry (travel_m given)
  // the heading's shift is known and the box moved 0.8 heights in the scene;
  // a video (no odometry, heading 0) has only the image bound, 1.0.
  const cv::Mat frame = scene.render({target});
  const track::TrackResult here{target.box(), 0.9, 20.0, false};
  track::TrackResult jumped = here;
  jumped.box.x_px -= 60.0;
  rd.start(frame, target.box());
  ASSERT_FALSE(rd.on_tracking(frame, here, std::nullopt, 0.0, std::nullopt).lost);
  EXPECT_FALSE(rd.on_tracking(frame, jumped, std::nullopt, 20.0, std::nullopt).lost);
  rd.start(frame, target.box());
  ASSERT_FALSE(rd.on_tracking(frame, here, std::nullopt, 0.0, 0.0).lost);
  const LossVerdict v = rd.on_tracking(frame, jumped, std::nullopt, 20.0, 0.0);
  EXPECT_TRUE(v.lost);
  EXPECT_EQ(v.cause, LossCause::kPositionJump);
}

TEST_F(RedetectorScenario, returning_target_is_reacquired_within_20_px) {
  ASSERT_GT(walk_out_left(), 0);
  // Away for a second, then it walks back in from the left at 3 px/frame.
  const cv::Mat empty = scene.render({});
  for (int i = 0; i < 30; ++i) EXPECT_FALSE(rd.search(empty, i / kFps).has_value());
  target.center = {25.0, 120.0};  // fully in view (half width 20)
  std::optional<core::Box> found;
  int i = 30;
  for (; i < 60 && !found; ++i) {
    target.center.x_px += 3.0;
    detector.visible = {target};
    found = rd.search(scene.render({target}), i / kFps);
  }
  ASSERT_TRUE(found.has_value());
  EXPECT_LE(i - 30, 5);  // confirm_passes = 2 passes, plus strips when the gate is wide
  EXPECT_LE(core::center_distance_px(*found, target.box()), 20.0);
  EXPECT_FALSE(rd.lost());
  EXPECT_EQ(tracker.resumes, 1);
  // Tracking goes on from the resumed model.
  target.center.x_px += 3.0;
  const cv::Mat next = scene.render({target});
  const auto r = tracker.update(next);
  EXPECT_FALSE(rd.on_tracking(next, r).lost);
  EXPECT_LE(core::center_distance_px(r.box, target.box()), 20.0);
}

TEST_F(RedetectorScenario, target_next_to_a_stranger_is_reacquired_not_the_stranger) {
  ASSERT_GT(walk_out_left(), 0);
  target.center = {60.0, 120.0};
  stranger.center = {130.0, 120.0};
  detector.visible = {target, stranger};
  const cv::Mat frame = scene.render({target, stranger});
  std::optional<core::Box> found;
  for (int i = 0; i < 10 && !found; ++i) found = rd.search(frame, 0.2 + i / kFps);
  ASSERT_TRUE(found.has_value());
  EXPECT_LE(core::center_distance_px(*found, target.box()), 20.0);
}

TEST_F(RedetectorScenario, rule1_gate_follows_the_ego_motion) {
  ASSERT_GT(walk_out_left(), 0);
  // The target reappears 400 px right of where it left: too far for the
  // gate right after the loss (radius 1 height + growth), unless the robot's
  // own rotation explains the shift. The frame is widened to hold it.
  Scene wide{640, 240, 5};
  target.center = {rd.last_box().center().x_px + 400.0, 120.0};
  detector.visible = {target};
  const cv::Mat frame = wide.render({target});
  const double t = 0.1;
  ASSERT_LT(rd.gate_radius_px(100.0, t, 0.0), 400.0);
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(rd.search(frame, t).has_value());
  // Later, with the rotation known. Later by more than rule 2's window
  // (unique_window_s): the passes above saw the same image under another
  // ego-motion, which a real camera cannot (the scene would have moved).
  const double later = t + RedetectParams{}.rules.unique_window_s + 0.05;
  ASSERT_LT(rd.gate_radius_px(100.0, later, 0.0), 400.0);
  std::optional<core::Box> found;
  for (int i = 0; i < 6 && !found; ++i) found = rd.search(frame, later, 400.0);
  ASSERT_TRUE(found.has_value());
  EXPECT_LE(core::center_distance_px(*found, target.box()), 20.0);
}

TEST_F(RedetectorScenario, returning_target_the_detector_misses_is_found_by_the_probe_row) {
  ASSERT_GT(walk_out_left(), 0);
  // Back in view 60 px right of where it left, the people detector blind
  // (a small or partly visible person): only the memorised filter, probed
  // along the gate, can find it.
  target.center = {rd.last_box().center().x_px + 60.0, 120.0};
  detector.visible = {};
  const cv::Mat frame = scene.render({target});
  std::optional<core::Box> found;
  for (int i = 0; i < 10 && !found; ++i) found = rd.search(frame, 0.3 + i / kFps);
  ASSERT_TRUE(found.has_value());
  EXPECT_LE(core::center_distance_px(*found, target.box()), 20.0);
}

/// A target climbing (6 px/frame up a 480 px tall view) is lost where it
/// was (the guider's decision) and stands, when it is in view again, 1.5
/// heights above that, the people detector blind. Returns whether 40 passes
/// (1.3 s) re-acquire it within 20 px, with the gate's vertical motion
/// growth at `gain`.
bool climber_found_above(double gain) {
  Scene tall{320, 480, 4};
  Figure climber{textured_figure(40, 100, 11), {160.0, 380.0}};
  RedetectParams params = ncc_params();
  params.rules.gate_motion_gain = gain;
  testing::Rig rig{params};
  const cv::Mat first = tall.render({climber});
  EXPECT_TRUE(rig.start(first, climber.box()));
  for (int i = 0; i < 20; ++i) {
    climber.center.y_px -= 6.0;
    EXPECT_FALSE(rig.track(tall.render({climber})).lost);
  }
  rig.rd.declare_lost(first.size());
  climber.center.y_px = rig.rd.last_box().center().y_px - 150.0;
  const cv::Mat frame = tall.render({climber});
  for (int i = 0; i < 40; ++i) {
    if (const auto found = rig.rd.search(frame, i / kFps)) {
      return core::center_distance_px(*found, climber.box()) <= 20.0;
    }
  }
  return false;
}

TEST(RedetectorGate, target_seen_climbing_is_found_above_where_it_was_lost) {
  // The flat gate's vertical half extent is 0.75 h + 0.25 radius: 75 +
  // 0.25 x 100 x (1 + 1.3 s) = 132 px after 40 passes, short of 150, and
  // the one probe row at the last height reaches +-75 px (the template, 100
  // px, in a 250 px window). Climbing at 6 px/frame the target may have
  // risen 6 px per pass: after 19 passes 114 px, and rows 75 px apart then
  // reach 150 px (the last within half a step of the reach).
  EXPECT_FALSE(climber_found_above(0.0));
  EXPECT_TRUE(climber_found_above(RuleParams{}.gate_motion_gain));
}

/// A rider (a surfer on a wave) climbing 12 px/frame, 0.12 heights, far
/// above a walker's bob (gate_motion_floor 0.05), is lost (the guider's decision)
/// and keeps climbing 12 px per search pass in view, the people detector
/// blind; with `twin`, a look-alike (its texture) stands still 150 px to its
/// side. Confirmation takes 8 passes, so rule 2's history (unique_window_s
/// 0.3 s, 9 passes) holds the rider's own places up to 96 px below.
/// Returns whether 14 passes adopt a box within 20 px of the rider.
bool rising_rider_adopted(bool twin) {
  Scene tall{320, 640, 4};
  Figure rider{textured_figure(40, 100, 11), {100.0, 560.0}};
  RedetectParams params = ncc_params();
  params.rules.confirm_passes = 8;
  testing::Rig rig{params};
  const cv::Mat first = tall.render({rider});
  EXPECT_TRUE(rig.start(first, rider.box()));
  for (int i = 0; i < 20; ++i) {
    rider.center.y_px -= 12.0;
    EXPECT_FALSE(rig.track(tall.render({rider})).lost);
  }
  rig.rd.declare_lost(first.size());
  const Figure other{rider.texture, {250.0, rider.center.y_px - 40.0}};
  for (int i = 0; i < 14; ++i) {
    rider.center.y_px -= 12.0;
    const cv::Mat frame = twin ? tall.render({rider, other}) : tall.render({rider});
    if (const auto found = rig.rd.search(frame, i / kFps)) {
      return core::center_distance_px(*found, rider.box()) <= 20.0;
    }
  }
  return false;
}

TEST(RedetectorRule2, rider_is_not_refused_for_its_own_place_a_few_passes_before) {
  // An older response counts as elsewhere only beyond where the target may
  // have moved since: a walker's distance (unique_speed_heights_s, 3.3 px
  // a pass here) plus, vertically, the target's own excess vertical speed
  // before the loss (7 px a pass). With the walker's distance alone the
  // rider's place 6 passes before (72 px) is "elsewhere" (50 + 20 px) and
  // every pass from the 7th refuses it (the Surfer at frame 181 in
  // followd-eval --long-term, refused for its own place at frame 179).
  EXPECT_TRUE(rising_rider_adopted(false));
}

TEST(RedetectorRule2, rider_next_to_a_look_alike_is_still_refused) {
  // The vertical allowance is no licence sideways: the twin 150 px to the
  // side is elsewhere (beyond a width plus a walker's distance).
  EXPECT_FALSE(rising_rider_adopted(true));
}

/// The target lost standing at x 300 (the guider's decision) comes back
/// into view at x 170 and crosses it at 20 px per search pass, with no
/// ego-motion known (a camera turning back without odometry: the whole scene
/// slides); the people detector is blind. 20 px a pass is six times a
/// walker's distance (unique_speed_heights_s, 3.3 px), so the target's place
/// three passes before is beyond a width plus that. Confirmation takes 8
/// passes. With `twin`, a look-alike (its texture) stands still 180 px
/// to its side. Returns whether 12 passes adopt a box within 20 px of it.
bool sliding_target_adopted(bool own_trail, bool twin) {
  Scene wide{640, 240, 6};
  Figure target{textured_figure(40, 100, 11), {300.0, 120.0}};
  RedetectParams params = ncc_params();
  params.rules.confirm_passes = 8;
  params.rules.unique_own_trail = own_trail;
  testing::Rig rig{params};
  const cv::Mat first = wide.render({target});
  EXPECT_TRUE(rig.start(first, target.box()));
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(rig.track(first).lost);
  rig.rd.declare_lost(first.size());
  target.center.x_px = 170.0;
  for (int i = 0; i < 12; ++i) {
    target.center.x_px += 20.0;
    const Figure other{target.texture, {target.center.x_px - 180.0, 120.0}};
    const cv::Mat frame = twin ? wide.render({target, other}) : wide.render({target});
    if (const auto found = rig.rd.search(frame, 0.2 + i / kFps)) {
      return core::center_distance_px(*found, target.box()) <= 20.0;
    }
  }
  return false;
}

TEST(RedetectorRule2, target_sliding_across_the_view_is_not_refused_for_its_own_trail) {
  // The pending candidate's places in the passes that accepted it are its
  // own, however fast it moved between them (rules.unique_own_trail): without
  // that, from the 4th pass on its place 3 passes before (60 px) is
  // "elsewhere" (40 + 10 px) and every pass refuses it (followd-eval
  // --long-term followd-noego, Couple 69: refused at 77 for 75's place).
  EXPECT_FALSE(sliding_target_adopted(false, false));
  EXPECT_TRUE(sliding_target_adopted(true, false));
}

TEST(RedetectorRule2, sliding_target_followed_by_a_look_alike_is_still_refused) {
  // The trail is the candidate's own places only: the twin, 180 px away
  // in every pass, stays elsewhere.
  EXPECT_FALSE(sliding_target_adopted(true, true));
}

TEST_F(RedetectorScenario, two_look_alikes_are_not_adopted) {
  ASSERT_GT(walk_out_left(), 0);
  // Two figures with the target's own texture: each alone would pass rule 3,
  // but the target is unique, so neither may be adopted.
  Figure twin{textured_figure(40, 100, 11), {150.0, 120.0}};
  target.center = {60.0, 120.0};
  detector.visible = {target, twin};
  const cv::Mat frame = scene.render({target, twin});
  for (int i = 0; i < 30; ++i) EXPECT_FALSE(rd.search(frame, 0.2 + i / kFps).has_value()) << "pass " << i;
  EXPECT_TRUE(rd.lost());
  EXPECT_GE(rd.last_pass().best_peak,
            params.rules.accept_threshold);  // rejected on the margin, not the response
}

/// After a loss, `figure` stands alone where the target left (x 40), found by
/// the detector: whether 30 search passes (one second) adopt it.
bool adopted_alone_where_the_target_left(testing::Rig& rig, const Scene& scene, Figure figure) {
  figure.center = {40.0, 120.0};
  rig.detector.visible = {figure};
  const cv::Mat frame = scene.render({figure});
  for (int i = 0; i < 30; ++i) {
    if (rig.rd.search(frame, 0.2 + i / kFps)) return true;
  }
  return false;
}

/// A look-alike (the target's own texture and clothes) stands in view at x
/// 280 while the target is tracked walking out on the left; once the
/// target is lost the look-alike stands where it left (x 40), found by the
/// detector. Returns whether 30 passes adopt it, with `impostor_probes`
/// places probed away from the target per tracked frame.
bool adopts_a_look_alike_seen_while_tracking(std::int64_t impostor_probes) {
  Scene scene{320, 240, 3};
  Figure target{textured_figure(40, 100, 11), {160, 120}};
  Figure look_alike{target.texture, {280, 120}};
  RedetectParams params = ncc_params();
  params.rules.impostor_probes = impostor_probes;
  testing::Rig rig{params};
  EXPECT_TRUE(rig.start(scene.render({target, look_alike}), target.box()));
  bool lost = false;
  for (int i = 1; i < 100 && !lost; ++i) {
    target.center.x_px -= 5.0;
    lost = rig.track(scene.render({target, look_alike})).lost;
  }
  EXPECT_TRUE(lost);
  return adopted_alone_where_the_target_left(rig, scene, look_alike);
}

TEST(RedetectorRule2, look_alike_seen_in_view_while_the_target_was_tracked_is_not_adopted) {
  // The memory answered the look-alike (NCC about 1, probed along the
  // target's row) as high as the target while tracking: nothing it answers
  // can be told apart from it (rule 2 needs unique_ratio x that), so it is
  // not adopted. The control: without the probes the same look-alike passes
  // every rule (it is the target's texture and clothes) and is adopted.
  EXPECT_FALSE(adopts_a_look_alike_seen_while_tracking(RuleParams{}.impostor_probes));
  EXPECT_TRUE(adopts_a_look_alike_seen_while_tracking(0));
}

/// Starts `rig` on `target` and tracks it walking left at 5 px/frame with
/// the presence check on and `beside` walking along (drawn behind it), the
/// people detector seeing both, until the target is lost; false: never.
bool walk_out_beside(testing::Rig& rig, const Scene& scene, Figure& target, Figure& beside) {
  if (!rig.start(scene.render({beside, target}), target.box())) return false;
  for (int i = 1; i < 100; ++i) {
    target.center.x_px -= 5.0;
    beside.center.x_px -= 5.0;
    rig.detector.visible = {beside, target};
    if (rig.track(scene.render({beside, target}), i / kFps).lost) return true;
  }
  return false;
}

/// The target is tracked walking out on the left with the presence check
/// on, a second figure with `beside_texture` walking `beside_dx` px to its
/// right (drawn behind it), the people detector seeing both. Once the
/// target is lost, the figure (`target_back` false) or the target stands
/// where it left (x 40), alone. Returns whether 30 passes adopt it.
bool adopts_after_a_walk_beside(const cv::Mat& beside_texture, double beside_dx, bool impostor_people,
                                bool target_back) {
  Scene scene{320, 240, 3};
  Figure target{textured_figure(40, 100, 11), {160, 120}};
  Figure beside{beside_texture.empty() ? target.texture : beside_texture, {160 + beside_dx, 120}};
  RedetectParams params = ncc_params();
  params.rules.impostor_people = impostor_people;
  testing::Rig rig{params};
  EXPECT_TRUE(walk_out_beside(rig, scene, target, beside));
  return adopted_alone_where_the_target_left(rig, scene, target_back ? target : beside);
}

TEST(RedetectorRule2, look_alike_walking_right_beside_the_target_is_not_adopted) {
  // PETS09 (followd-eval --long-term, f101): a walker beside and behind the
  // target answered the frozen memory 0.44 against the target's 0.18-0.33
  // and was adopted; the probes along the row keep two widths off the
  // target and never answered him. Here a look-alike (the target's texture
  // and clothes) walks 45 px beside it, 5 px between them: probed where the
  // presence check's detector found it, the memory's answer to it is rule
  // 2's bar in view, and nothing it answers that high is adopted. The
  // control: without those probes the same look-alike is adopted.
  EXPECT_FALSE(adopts_after_a_walk_beside(cv::Mat(), 45.0, true, false));
  EXPECT_TRUE(adopts_after_a_walk_beside(cv::Mat(), 45.0, false, false));
}

TEST(RedetectorRule2, stranger_overlapping_the_target_does_not_block_its_return) {
  // A stranger half behind the target (25 px off, 40 px wide): the probe at
  // the stranger's detection finds its peak on the target itself, which is
  // the target's own answer, not an impostor's; counted, it would block the
  // target's return (NCC 1.0). The target comes back alone and is adopted.
  EXPECT_TRUE(adopts_after_a_walk_beside(textured_figure(40, 100, 22), 25.0, true, true));
}

/// How the target comes back smaller (walked away from the camera while out of view).
struct BackSmaller {
  double rescale_probe_ratio = RuleParams{}.rescale_probe_ratio;
  cv::Size size{26, 65};  ///< its size back (it left 40 x 100)
  double from_s = 0.2;    ///< the first pass, seconds after the loss
  std::optional<DepthModel> depth;
  double walk_speed_m_s = RuleParams{}.search_walk_speed_m_s;
};

/// Back at half its size (20 x 50) `from_s` after the loss.
BackSmaller at_half_size(double from_s, std::optional<DepthModel> depth,
                         double walk_speed_m_s = RuleParams{}.search_walk_speed_m_s) {
  BackSmaller b;
  b.size = {20, 50};
  b.from_s = from_s;
  b.depth = depth;
  b.walk_speed_m_s = walk_speed_m_s;
  return b;
}

/// The target walks out on the left and comes back `back.size` (walked away
/// from the camera while out of view), alone, found by the detector at that
/// size. Returns the box adopted within 30 passes, with the detection
/// probed at its own height when it differs from the memory's by more than
/// `rescale_probe_ratio`.
std::optional<core::Box> reacquired_back_smaller(const BackSmaller& back_as) {
  Scene scene{320, 240, 3};
  Figure target{textured_figure(40, 100, 11), {160, 120}};
  RedetectParams params = ncc_params();
  params.rules.rescale_probe_ratio = back_as.rescale_probe_ratio;
  params.rules.search_walk_speed_m_s = back_as.walk_speed_m_s;
  testing::Rig rig{params};
  if (back_as.depth) rig.rd.set_depth_model(*back_as.depth);
  EXPECT_GT(walk_until_lost(scene, target, rig.tracker, rig.rd), 0);
  cv::Mat smaller;
  cv::resize(target.texture, smaller, back_as.size, 0, 0, cv::INTER_AREA);
  const Figure back{smaller, {60.0, 120.0}};
  rig.detector.visible = {back};
  const cv::Mat frame = scene.render({back});
  for (int i = 0; i < 30; ++i) {
    if (auto box = rig.rd.search(frame, back_as.from_s + i / kFps)) return box;
  }
  return std::nullopt;
}

TEST(RedetectorScale, target_back_smaller_is_verified_at_its_own_height) {
  // Probed on a sample scaled for the memory's 100 px, the 65 px person
  // fills under half the template's area (NCC well under rule 3's bar), so
  // it is not re-acquired; scaled for the detection's 65 px the person
  // fills the template (the same texture: NCC near 1) and is re-acquired
  // at that height, located within 20 px (60, 120).
  const auto box = reacquired_back_smaller({});
  ASSERT_TRUE(box.has_value());
  EXPECT_NEAR(box->center().x_px, 60.0, 20.0);
  EXPECT_NEAR(box->center().y_px, 120.0, 20.0);
  EXPECT_NEAR(box->h_px, 65.0, 6.5);
  BackSmaller memory_height_only;
  memory_height_only.rescale_probe_ratio = 10.0;
  EXPECT_FALSE(reacquired_back_smaller(memory_height_only).has_value());
}

// A camera with fy 300 px on 240-row frames: the 100 px target, 1.7 m
// tall, stood 5.1 m away when it was lost. Walking away at 1.5 m/s it is
// half as tall (10.2 m) 3.4 s later at the soonest.
constexpr DepthModel kDepth{300.0, 240.0, 1.7};

TEST(RedetectorSizeRange, target_back_at_half_its_size_seconds_after_the_loss_is_reacquired_at_its_height) {
  // 5 s after the loss it may be up to (5.1 + 7.5) / 5.1 = 2.47x smaller:
  // the 50 px person (ratio 2, outside max_size_ratio 1.6) is a candidate,
  // probed at its own height, and re-acquired there.
  const auto box = reacquired_back_smaller(at_half_size(5.0, kDepth));
  ASSERT_TRUE(box.has_value());
  EXPECT_NEAR(box->center().x_px, 60.0, 20.0);
  EXPECT_NEAR(box->h_px, 50.0, 5.0);
  // Without the depth model (or with no walking speed) the range stays at
  // max_size_ratio and the detection is dropped as the wrong size.
  EXPECT_FALSE(reacquired_back_smaller(at_half_size(5.0, std::nullopt)).has_value());
  EXPECT_FALSE(reacquired_back_smaller(at_half_size(5.0, kDepth, 0.0)).has_value());
}

TEST(RedetectorSizeRange, a_person_half_the_target_size_right_after_the_loss_is_not_adopted) {
  // 0.2-1.2 s after the loss the target can be at most (5.1 + 1.8) / 5.1 =
  // 1.35x smaller (the range stays max_size_ratio 1.6): a 50 px person
  // there, in every other way the target's image, is someone else.
  EXPECT_FALSE(reacquired_back_smaller(at_half_size(0.2, kDepth)).has_value());
}

TEST(RedetectorSizeRange, the_range_widens_with_the_time_since_the_person_was_last_seen) {
  Scene scene{320, 240, 3};
  Figure target{textured_figure(40, 100, 11), {160, 120}};
  testing::Rig rig{ncc_params()};
  rig.rd.set_depth_model(kDepth);
  ASSERT_GT(walk_until_lost(scene, target, rig.tracker, rig.rd), 0);
  const double narrow = RuleParams{}.max_size_ratio;
  const double d = 300.0 * 1.7 / rig.rd.last_box().h_px;
  EXPECT_DOUBLE_EQ(rig.rd.search_size_ratio(0.0, 240), narrow);
  EXPECT_NEAR(rig.rd.search_size_ratio(6.0, 240), (d + 1.5 * 6.0) / d, 1e-9);
  // Frames twice the camera's height: fy 600 px, the person twice as far.
  EXPECT_NEAR(rig.rd.search_size_ratio(6.0, 480), (2.0 * d + 1.5 * 6.0) / (2.0 * d), 1e-9);
  EXPECT_DOUBLE_EQ(rig.rd.search_size_ratio(60.0, 240), RuleParams{}.search_max_size_ratio);
  EXPECT_THROW(rig.rd.set_depth_model({0.0, 240.0, 1.7}), std::invalid_argument);
}

/// The target walks out on the left and comes back where it left (x 40),
/// alone, found by the detector; from the loss on the reference answers it
/// with `reference_psr_scale` x the PSR it would have. Returns whether 30
/// passes re-acquire it.
bool reacquired_with_a_dull_reference(double reference_psr_scale) {
  Scene scene{320, 240, 3};
  Figure target{textured_figure(40, 100, 11), {160, 120}};
  NccTracker tracker;
  testing::DullReference memory{tracker};
  OracleDetector detector;
  testing::NoCost no_cost;
  // The strict rule 3 alone (the only one after a no_person loss): no colour
  // or impostor tier, which would vouch for the target on its clothes here.
  RedetectParams params = ncc_params();
  params.rules.colour_tier_relative = 0.0;
  params.rules.impostor_probes = 0;
  Redetector rd{params, detector, memory};
  rd.set_cost_model(&no_cost);
  EXPECT_GT(walk_until_lost(scene, target, tracker, rd), 0);
  memory.reference_psr_scale = reference_psr_scale;
  target.center = {40.0, 120.0};
  detector.visible = {target};
  const cv::Mat frame = scene.render({target});
  for (int i = 0; i < 30; ++i) {
    if (rd.search(frame, 0.2 + i / kFps)) return true;
  }
  return false;
}

TEST(RedetectorReference, target_the_reference_answers_less_sharply_is_reacquired) {
  // Returning targets answer the reference with a PSR about 0.70 of its
  // level (median in followd-eval --long-term; other people 0.94): at 0.75
  // (under rule 3's 0.85 x level, above the loss floor min_psr) the target,
  // otherwise its own image, is re-acquired. Only a PSR under the floor
  // (0.05 x: under 3 for the NCC fake's levels of about 10-20) refuses it.
  EXPECT_TRUE(reacquired_with_a_dull_reference(0.75));
  EXPECT_FALSE(reacquired_with_a_dull_reference(0.05));
}

/// The target (textured, standing at x 160) is tracked for `tracked_s` on
/// the frames' clock, with a look-alike (its own texture and clothes) in view
/// at x 280 until `look_alike_gone_s`; in the last second the target walks
/// out on the left and is lost. It then comes back where it left (x 40),
/// alone, found by the detector. Returns whether 30 passes re-acquire it.
bool reacquired_after_a_look_alike(double look_alike_gone_s, double tracked_s, double impostor_window_s) {
  Scene scene{320, 240, 3};
  Figure target{textured_figure(40, 100, 11), {160, 120}};
  Figure look_alike{target.texture, {280, 120}};
  RedetectParams params = ncc_params();
  params.rules.impostor_window_s = impostor_window_s;
  testing::Rig rig{params};
  const auto in_view = [&](double t) {
    return t < look_alike_gone_s ? std::vector<Figure>{target, look_alike} : std::vector<Figure>{target};
  };
  EXPECT_TRUE(rig.start(scene.render(in_view(0.0)), target.box()));
  bool lost = false;
  for (int i = 1; !lost && i < static_cast<int>((tracked_s + 2.0) * kFps); ++i) {
    const double t = i / kFps;
    if (t > tracked_s - 1.0) target.center.x_px -= 5.0;
    rig.detector.visible = in_view(t);
    lost = rig.track(scene.render(in_view(t)), t).lost;
  }
  EXPECT_TRUE(lost);
  target.center = {40.0, 120.0};
  rig.detector.visible = {target};
  const cv::Mat frame = scene.render({target});
  for (int i = 0; i < 30; ++i) {
    if (rig.rd.search(frame, 0.2 + i / kFps)) return true;
  }
  return false;
}

TEST(RedetectorRule2, look_alike_seen_long_before_the_loss_no_longer_blocks_the_target) {
  // The memory answered the look-alike (NCC about 1) as high as the target:
  // while that answer holds, nothing it answers is unique, the returning
  // target included (rule 2 needs unique_ratio x the answer). With a 2 s
  // window (impostor_window_s; shorter than the default 10 s to keep the
  // test short), a look-alike gone 3 s before the loss of a 4 s track is
  // forgotten: the target is re-acquired. Without the window (0: the
  // maximum over the whole track) the same target is refused.
  EXPECT_TRUE(reacquired_after_a_look_alike(1.0, 4.0, 2.0));
  EXPECT_FALSE(reacquired_after_a_look_alike(1.0, 4.0, 0.0));
}

TEST(RedetectorRule2, look_alike_seen_just_before_the_loss_still_blocks_the_target) {
  // The same look-alike gone 1 s before the loss, inside the 2 s window: it
  // may be the one that comes back, so nothing is adopted. (With a 0.5 s
  // window it is forgotten: the window, not something else, decides.)
  EXPECT_FALSE(reacquired_after_a_look_alike(3.0, 4.0, 2.0));
  EXPECT_TRUE(reacquired_after_a_look_alike(3.0, 4.0, 0.5));
}

/// Charges 2 ms per probe and nothing for the detector.
class TwoMsProbes final : public PassCostModel {
 public:
  [[nodiscard]] double probe_ms() const override { return 2.0; }
  [[nodiscard]] double detect_ms(const SearchRegion&) const override { return 0.0; }
};

TEST_F(RedetectorScenario, a_cost_model_not_the_clock_decides_how_much_a_pass_probes) {
  params.detector.budget_ms = 10.0;
  Redetector charged{params, detector, tracker};
  const TwoMsProbes cost;
  charged.set_cost_model(&cost);
  ASSERT_GT(walk_until_lost(scene, target, tracker, charged), 0);
  const cv::Mat empty = scene.render({});
  ASSERT_FALSE(charged.search(empty, 0.0).has_value());
  // Reserved for finishing: 1 re-location probe (relocate_iterations 2) and
  // the reference check = 4 ms. Row probes go on while charged + 2 + 4 <= 10:
  // at 0, 2 and 4 ms, so 3 probes; then the re-location of the best (2 ms,
  // 8 ms charged; the second does not fit: 8 + 4 > 10). Nothing passes on
  // the empty background, so no reference probe is charged.
  EXPECT_EQ(charged.last_pass().candidates, 3);
  EXPECT_DOUBLE_EQ(charged.last_pass().ms, 8.0);
}

/// `target` tracked for a second standing, then declared lost; returns the
/// empty scene the search then looks at.
cv::Mat lost_after_a_second_standing(Redetector& rd, NccTracker& tracker, const Scene& scene,
                                     const Figure& target) {
  const cv::Mat frame = scene.render({target});
  EXPECT_TRUE(tracker.init(frame, target.box()));
  rd.start(frame, target.box());
  for (int i = 1; i <= 30; ++i) (void)rd.on_tracking(frame, tracker.update(frame));
  rd.declare_lost(frame.size());
  return scene.render({});
}

/// The simulator's detector and budget (HOG, charged by FixedCostModel at
/// the daemon's 30 ms) under the NCC fake's memory: `target` is lost after a
/// second standing and searched for 20 passes on the empty scene. Returns
/// the passes that ran the people detector.
int detector_passes_after_losing(Redetector& rd, NccTracker& tracker, const Scene& scene,
                                 const Figure& target) {
  const cv::Mat empty = lost_after_a_second_standing(rd, tracker, scene, target);
  int ran = 0;
  for (int i = 0; i < 20; ++i) {
    (void)rd.search(empty, i / kFps);
    if (rd.last_pass().detections >= 0) ++ran;
  }
  return ran;
}

TEST(RedetectorBudget, detector_time_learnt_on_a_far_person_does_not_keep_it_off_a_near_one) {
  // The long walk with the trail drive on, lap 2's pillar (654-662 s): the
  // detector ran in none of the search's passes while she stood in view,
  // the strip's expected time 99.5 ms against the 30 ms budget. It was
  // planned by a time per strip pixel learnt in the last search that ran it
  // (315 s, a far person: the region magnified 2.5x), but a near person's
  // region is shrunk (0.38x for 400 px): the same pixel is some 40 times
  // cheaper to scan. The estimate only changes when the detector runs, and
  // the strip narrows to no less than 1.5 person heights: it never ran again.
  RedetectParams params = ncc_params();
  params.detector.budget_ms = RedetectParams{}.detector.budget_ms;
  Scene scene{640, 480, 5};
  NccTracker tracker;
  HogPeopleDetector hog{params.detector, params.rules.max_size_ratio};
  track::KcfTracker unused{track::TrackerParams{}};
  const KcfAppearance never_frozen{unused};  // probes are charged nothing: the detector's charge decides
  const FixedCostModel costs{hog, never_frozen};
  Redetector rd{params, hog, tracker};
  rd.set_cost_model(&costs);
  const int detector_share = static_cast<int>(20 / params.detector.every_passes);
  const Figure far{textured_figure(24, 60, 11), {320, 240}};
  ASSERT_EQ(detector_passes_after_losing(rd, tracker, scene, far), detector_share);
  const Figure near{textured_figure(96, 400, 12), {320, 240}};
  // Each of its passes fits the budget: the whole image scanned at 0.38x,
  // about 5 ms charged.
  EXPECT_EQ(detector_passes_after_losing(rd, tracker, scene, near), detector_share);
}

/// A people detector whose calls take their time on a stepped clock: the
/// first call `first` (the machine busy for a moment), every later one
/// `later`. It finds nobody.
class SlowOnceDetector final : public Detector {
 public:
  SlowOnceDetector(hal::sim::SteppedClock& clock, core::Duration first, core::Duration later)
      : clock_(clock), first_(first), later_(later) {}
  int calls = 0;
  void detect(const cv::Mat&, const SearchRegion&, std::vector<Detection>& out) override {
    clock_.advance(calls++ == 0 ? first_ : later_);
    out.clear();
  }

 private:
  hal::sim::SteppedClock& clock_;
  core::Duration first_;
  core::Duration later_;
};

TEST(RedetectorBudget, one_slow_detector_call_does_not_keep_it_off_for_the_rest_of_the_search) {
  // The daemon plans the search's detector strips with the time it measured
  // (no cost model). The estimate changes only when the detector runs and a
  // strip is never narrower than 1.5 person heights, so a first call slowed
  // by a load spike (200 ms against the 30 ms budget: even the strip narrowed
  // for it is expected at 77 ms) kept the detector off for every later
  // pass of the search, the machine idle again. Lowered on each skip, the
  // estimate lets it run again and learn the real time (1 ms). On a stepped
  // clock only the detector takes time (the probes take none), so which
  // passes run it is exact.
  RedetectParams params = ncc_params();
  params.detector.budget_ms = RedetectParams{}.detector.budget_ms;
  Scene scene{320, 240, 5};
  NccTracker tracker;
  hal::sim::SteppedClock clock;
  SlowOnceDetector detector{clock, std::chrono::milliseconds(200), std::chrono::milliseconds(1)};
  Redetector rd{params, detector, tracker, clock};
  const cv::Mat empty =
      lost_after_a_second_standing(rd, tracker, scene, {textured_figure(24, 60, 11), {160, 120}});
  constexpr int kPasses = 60;
  std::vector<int> ran;  // the passes that ran the detector
  int ran_late = 0;      // of them, in the second half of the search
  for (int i = 0; i < kPasses; ++i) {
    (void)rd.search(empty, i / kFps);
    if (rd.last_pass().detections < 0) continue;
    ran.push_back(i);
    if (i >= kPasses / 2) ++ran_late;
  }
  EXPECT_EQ(detector.calls, static_cast<int>(ran.size()));
  // Every detector pass of the second half runs (every_passes 2: 15 of 15).
  // Without the decay none does: the slow call stays the only one.
  const int share = kPasses / 2 / static_cast<int>(params.detector.every_passes);
  EXPECT_EQ(ran_late, share);
  // How it gets there. The slow call is the first pass's (no estimate yet).
  ASSERT_GE(ran.size(), 2U) << "the detector never ran again after its slow first call";
  EXPECT_EQ(ran[0], 0);
  // Its next strip is expected at 76.8 ms (pass 2); lowered x0.8 a skip,
  // 61.4, 49.2, 39.3 and 31.5 ms skip too (passes 4-10), and 25.2 ms fits
  // the 30 ms: the 6th detector pass after the slow one runs.
  EXPECT_EQ(ran[1], 12);
  // Then, on the 1 ms calls, the estimate's deviation first learns the jump
  // from 200 ms, so a few passes skip again (14, 16, 22) before every
  // detector pass runs from 24 on.
}

TEST_F(RedetectorScenario, assessment_passes_rule3_on_the_target_and_not_on_a_stranger) {
  ASSERT_GT(walk_out_left(), 0);
  target.center = {60.0, 120.0};
  stranger.center = {150.0, 120.0};
  const cv::Mat frame = scene.render({target, stranger});
  const Assessment at_target = rd.assess(frame, target.center, 0.3);
  const Assessment at_stranger = rd.assess(frame, stranger.center, 0.3);
  EXPECT_TRUE(at_target.rule3);
  EXPECT_LE(
      std::hypot(at_target.center.x_px - target.center.x_px, at_target.center.y_px - target.center.y_px),
      20.0);
  EXPECT_FALSE(at_stranger.rule3);
  EXPECT_LT(at_stranger.peak, at_target.peak);
}

/// The same person in a new pose: the lower half mirrored. The colours are
/// the same pixels; the NCC fake (like the filter) answers well under the
/// tracked level.
Figure in_a_new_pose(const Figure& f, core::Point2 at) {
  Figure moved{f.texture.clone(), at};
  const int legs = f.texture.rows / 2;
  cv::Mat lower = moved.texture.rowRange(legs, f.texture.rows);
  cv::flip(lower.clone(), lower, 1);
  return moved;
}

/// Who stood in view on the right while the target was tracked.
enum class Beside {
  kNobody,
  kTwin,     ///< a figure like the returning one: the target's clothes and shape, in the new pose
  kKitMate,  ///< another person in the target's clothes: its pixels mirrored left to right
};

/// A target in a red shirt and blue trousers walks out on the left; a figure
/// in its clothes and in a new pose then stands where it left. `beside`
/// stood in view on the right the whole time the target was tracked.
/// Returns the adopted box (nullopt: none in 30 passes) and the figure's
/// place.
struct TierOutcome {
  std::optional<core::Box> found;
  core::Box figure;
  PassReport last;  ///< the last pass
};
/// 30 search passes from `from_s` seconds lost with `figure` alone in view
/// (the detector finds it).
/// The same with `others` in view too (the detector finds them as well).
TierOutcome searched_with_in_view(testing::Rig& rig, const Scene& scene, const Figure& figure,
                                  const std::vector<Figure>& others, double from_s) {
  std::vector<Figure> all{figure};
  all.insert(all.end(), others.begin(), others.end());
  rig.detector.visible = all;
  const cv::Mat frame = scene.render(all);
  TierOutcome out;
  out.figure = figure.box();
  for (int i = 0; i < 30 && !out.found; ++i) out.found = rig.rd.search(frame, from_s + i / kFps);
  out.last = rig.rd.last_pass();
  return out;
}

TierOutcome searched_with_alone_in_view(testing::Rig& rig, const Scene& scene, const Figure& figure,
                                        double from_s) {
  return searched_with_in_view(rig, scene, figure, {}, from_s);
}

TierOutcome returns_in_a_new_pose(double colour_tier_relative, Beside beside,
                                  std::int64_t impostor_probes = 0) {
  Scene scene{320, 240, 3};
  const cv::Vec3b red_shirt(30, 30, 200);
  const cv::Vec3b blue_trousers(200, 60, 30);
  Figure target{testing::dressed_figure(40, 100, 11, red_shirt, blue_trousers), {160, 120}};
  Figure twin = in_a_new_pose(target, {280.0, 120.0});
  // Mirrored: the same colours in the same parts of the box (the colour
  // signature cannot tell), another luminance pattern (the filter can).
  if (beside == Beside::kKitMate) cv::flip(target.texture, twin.texture, 1);
  RedetectParams params = ncc_params();
  params.rules.colour_tier_relative = colour_tier_relative;
  params.rules.impostor_probes = impostor_probes;
  testing::Rig rig{params};
  const auto render = [&](const Figure& f) {
    return beside != Beside::kNobody ? scene.render({f, twin}) : scene.render({f});
  };
  EXPECT_TRUE(rig.start(render(target), target.box()));
  bool lost = false;
  for (int i = 1; i < 100 && !lost; ++i) {
    target.center.x_px -= 5.0;
    lost = rig.track(render(target)).lost;
  }
  EXPECT_TRUE(lost);
  return searched_with_alone_in_view(rig, scene, in_a_new_pose(target, {40.0, 120.0}), 0.2);
}

TEST(RedetectorColourTier, target_back_in_a_new_pose_is_reacquired_on_its_clothes) {
  // Strict rule 3 alone (tier off, the rule before the tier): the new pose
  // answers the memory below accept_relative x the tracked level, nobody is
  // adopted.
  const TierOutcome strict = returns_in_a_new_pose(0.0, Beside::kNobody);
  EXPECT_FALSE(strict.found.has_value());
  // It answered above the floor (accept_threshold 0.6) and under the strict
  // threshold (0.85 x a tracked NCC level of about 1): 0.65 here.
  EXPECT_GE(strict.last.best_peak, 0.6);
  EXPECT_LT(strict.last.best_peak, strict.last.threshold);
  // With the tier (default 0.5): the clothes vouch for it; it is the target.
  const TierOutcome tier =
      returns_in_a_new_pose(RedetectParams{}.rules.colour_tier_relative, Beside::kNobody);
  ASSERT_TRUE(tier.found.has_value());
  EXPECT_LE(core::center_distance_px(*tier.found, tier.figure), 20.0);
}

/// The target walks out on the left and stands back at x 40 in a new pose;
/// returns the tracker's peak on the first frame after the resume (0: not
/// resumed) and how often the tracker relearnt.
std::pair<double, int> tracked_after_a_return_in_a_new_pose(bool relearn_weak_resume, bool new_pose) {
  Scene scene{320, 240, 3};
  Figure target{testing::dressed_figure(40, 100, 11, {30, 30, 200}, {200, 60, 30}), {160, 120}};
  RedetectParams params = ncc_params();
  params.rules.relearn_weak_resume = relearn_weak_resume;
  testing::Rig rig{params};
  EXPECT_GT(walk_until_lost(scene, target, rig.tracker, rig.rd), 0);
  const Figure back = new_pose ? in_a_new_pose(target, {40.0, 120.0}) : Figure{target.texture, {40.0, 120.0}};
  if (!searched_with_alone_in_view(rig, scene, back, 0.2).found) return {0.0, rig.tracker.relearns};
  return {rig.tracker.update(scene.render({back})).peak, rig.tracker.relearns};
}

TEST(RedetectorColourTier, target_resumed_on_its_clothes_is_tracked_on_its_new_pose) {
  // Resumed on the colour tier, the memory's model answers the new pose
  // about 0.65 (what the tier adopted it on), a real tracker's soon too
  // little to keep it (PETS09 f106). Relearnt at the resume, the tracker
  // answers it as the target it tracks.
  const auto [kept_peak, kept_relearns] = tracked_after_a_return_in_a_new_pose(false, true);
  EXPECT_GT(kept_peak, 0.0);  // resumed
  EXPECT_LT(kept_peak, 0.8);
  EXPECT_EQ(kept_relearns, 0);
  const auto [relearnt_peak, relearns] = tracked_after_a_return_in_a_new_pose(true, true);
  EXPECT_GE(relearnt_peak, 0.95);
  EXPECT_EQ(relearns, 1);
  // Back in its own pose (strict rule 3) the memory's model is kept.
  const auto [strict_peak, strict_relearns] = tracked_after_a_return_in_a_new_pose(true, false);
  EXPECT_GE(strict_peak, 0.95);
  EXPECT_EQ(strict_relearns, 0);
}

TEST(RedetectorColourTier, figure_in_the_target_clothes_seen_while_tracking_is_not_adopted) {
  // The same figure in the same place, but it was in view (another person
  // in the same kit) while the target was tracked: its colours are among the
  // hard negatives, so they cannot vouch for it; strict rule 3 still refuses
  // it (the control above: the same figure is adopted when never seen).
  const TierOutcome seen = returns_in_a_new_pose(RedetectParams{}.rules.colour_tier_relative, Beside::kTwin);
  EXPECT_FALSE(seen.found.has_value());
  // Refused on the negatives: its colours are the target's (as alike as
  // the target to itself) and as alike to a patch seen in view.
  EXPECT_GE(seen.last.colour, seen.last.colour_level - 0.01);
  EXPECT_GE(seen.last.context, seen.last.colour - 0.01);
}

/// How the target was lost before its twin appeared.
enum class LostBy {
  kNoPerson,  ///< the presence check: the people detector stopped finding it on the box
  kGuider,    ///< the guider's own decision (declare_lost), at the same frame
};

/// The human long walk's twin (session 6): a target in a red shirt and blue
/// trousers stands tracked at x 160; the people detector finds it for the
/// first second, then no longer (it came too close for HOG) until the
/// presence check declares no_person after presence_misses misses (or, with
/// LostBy::kGuider, the guider declares it lost on that frame). The target
/// is then out of view and a twin in its clothes, in a new pose (the NCC
/// fake answers it well under the tracked level), stands 120 px away at x
/// 40, where the detector finds it. Returns what 30 passes adopted.
TierOutcome twin_after_a_loss(LostBy cause) {
  Scene scene{320, 240, 3};
  Figure target{testing::dressed_figure(40, 100, 11, {30, 30, 200}, {200, 60, 30}), {160, 120}};
  testing::Rig rig{ncc_params()};
  const cv::Mat frame = scene.render({target});
  EXPECT_TRUE(rig.start(frame, target.box()));
  rig.detector.visible = {target};
  int f = 1;
  for (; f <= 30; ++f) EXPECT_FALSE(rig.track(frame, f / kFps).lost);
  EXPECT_TRUE(rig.rd.presence().armed());
  rig.detector.visible.clear();
  LossVerdict v;
  for (; f < 600 && !v.lost; ++f) {
    if (cause == LostBy::kNoPerson) {
      v = rig.track(frame, f / kFps);
    } else {
      v = rig.rd.on_tracking(frame, rig.tracker.update(frame));  // same frames, no presence check
      // The frame no_person comes on: the last hit at 1.033 s (checks every
      // 0.25 s from 1/30 s), presence_misses 24 misses later, 7.033 s.
      if (f == 211) {
        rig.rd.declare_lost(frame.size());
        v.lost = true;
      }
    }
  }
  EXPECT_TRUE(v.lost);
  EXPECT_EQ(v.cause, cause == LostBy::kNoPerson ? LossCause::kNoPerson : LossCause::kNone);
  return searched_with_alone_in_view(rig, scene, in_a_new_pose(target, {40.0, 120.0}), 0.1);
}

TEST(RedetectorAfterNoPerson, twin_in_the_target_clothes_away_from_its_last_box_is_not_adopted) {
  // After a no_person loss the memory is seconds old (the last presence
  // hit) and the gate wide (grown by the time since that hit): the twin
  // 120 px away is inside it. Its response (NCC about 0.65 in the new pose)
  // is under the strict threshold (0.85 x about 1) and above the colour
  // tier's (0.5 x 1, and the 0.6 floor), its colours are the target's and
  // the detector confirms a person: only the colour tier could adopt it,
  // and after a no_person loss it does not.
  const TierOutcome after = twin_after_a_loss(LostBy::kNoPerson);
  EXPECT_FALSE(after.found.has_value());
  EXPECT_TRUE(after.last.best_in_gate);
  EXPECT_GE(after.last.best_peak, RedetectParams{}.rules.colour_tier_relative * 1.0);
  EXPECT_LT(after.last.best_peak, after.last.threshold);
  EXPECT_FALSE(after.last.colour_tier);
  // Control: the same frames and twin after a loss of another cause: the
  // colour tier adopts it (the refusal above is the guard's, not the scene's).
  const TierOutcome other = twin_after_a_loss(LostBy::kGuider);
  ASSERT_TRUE(other.found.has_value());
  EXPECT_LE(core::center_distance_px(*other.found, other.figure), 20.0);
}

/// The target stands tracked at x 160, found by the people detector for the
/// first second, then no longer (the presence check's miss run until
/// no_person, about 6 s); during that run (only) a figure in its clothes
/// stands beside the box at x 240 when `beside_in_the_miss_run`: what the
/// patches beside a box on background see when the person walked out from
/// under it. Then the target is back in a new pose at its last hit's place
/// (it stood: its walk leads there). Returns what 30 passes adopted.
TierOutcome back_after_a_miss_run(bool beside_in_the_miss_run) {
  Scene scene{320, 240, 3};
  const Figure target{testing::dressed_figure(40, 100, 11, {30, 30, 200}, {200, 60, 30}), {160, 120}};
  const Figure beside = in_a_new_pose(target, {240.0, 120.0});
  testing::Rig rig{ncc_params()};
  EXPECT_TRUE(rig.start(scene.render({target}), target.box()));
  rig.detector.visible = {target};
  LossVerdict v;
  for (int f = 1; f < 600 && !v.lost; ++f) {
    if (f == 31) rig.detector.visible.clear();
    const bool with_beside = beside_in_the_miss_run && f > 31;
    v = rig.track(with_beside ? scene.render({target, beside}) : scene.render({target}), f / kFps);
  }
  EXPECT_TRUE(v.lost);
  EXPECT_EQ(v.cause, LossCause::kNoPerson);
  return searched_with_alone_in_view(rig, scene, in_a_new_pose(target, target.center), 0.1);
}

TEST(RedetectorAfterNoPerson, what_was_beside_the_box_in_the_miss_run_is_no_hard_negative) {
  // After a no_person loss the hard negatives are those of the last
  // presence hit, as the memory and levels are: in the miss run the box was
  // on background and the person may have been beside it. Back in a new
  // pose (only the colour tier can adopt it) where its walk leads, the
  // target is re-acquired whether or not its clothes were seen beside the
  // box then (they were not beside it while it was found on the box).
  const TierOutcome alone = back_after_a_miss_run(false);
  ASSERT_TRUE(alone.found.has_value());
  const TierOutcome seen_beside = back_after_a_miss_run(true);
  ASSERT_TRUE(seen_beside.found.has_value());
  EXPECT_LE(core::center_distance_px(*seen_beside.found, seen_beside.figure), 20.0);
}

/// A target in the twin's clothes walks left at 1 px per frame (30 px/s)
/// across a 640 px wide view; the people detector finds it for the first
/// second (the presence hits: its walk), then no longer, until the presence
/// check declares no_person (7.03 s). Then a figure in its clothes and in a
/// new pose (the NCC fake answers it well under the tracked level, as an old
/// memory a returning person) stands at `x`. Returns what 30 passes adopted.
TierOutcome after_a_walk_a_figure_at(double x) {
  Scene scene{640, 240, 3};
  Figure target{testing::dressed_figure(40, 100, 11, {30, 30, 200}, {200, 60, 30}), {560, 120}};
  testing::Rig rig{ncc_params()};
  EXPECT_TRUE(rig.start(scene.render({target}), target.box()));
  LossVerdict v;
  for (int f = 1; f < 600 && !v.lost; ++f) {
    target.center.x_px -= 1.0;
    rig.detector.visible.clear();
    if (f <= 30) rig.detector.visible.push_back(target);
    v = rig.track(scene.render({target}), f / kFps);
  }
  EXPECT_TRUE(v.lost);
  EXPECT_EQ(v.cause, LossCause::kNoPerson);
  return searched_with_alone_in_view(rig, scene, in_a_new_pose(target, {x, 120.0}), 0.1);
}

TEST(RedetectorAfterNoPerson, walker_back_where_its_walk_leads_is_reacquired_on_its_clothes) {
  // The last hit at 1.03 s at x 529, the walk 30 px/s to the left: 6.1 s
  // later it leads to x 346, where the walker stands in a new pose. Only
  // the colour tier can adopt it (strict rule 3 refuses the new pose), and
  // after a no_person loss it does so only in the walk's gate.
  const TierOutcome back = after_a_walk_a_figure_at(346.0);
  ASSERT_TRUE(back.found.has_value());
  EXPECT_LE(core::center_distance_px(*back.found, back.figure), 20.0);
  EXPECT_TRUE(back.last.on_walk);
  EXPECT_TRUE(back.last.colour_tier);
}

TEST(RedetectorAfterNoPerson, twin_where_the_walk_came_from_is_not_adopted) {
  // The same figure (the target's clothes, the same new pose) at x 560,
  // where the walker came from: 214 px behind where its walk leads (the
  // walk's gate is 0.25 + 0.1 x 6.1 heights + half the 183 px walked = 178
  // px), well inside the rule-1 gate (7.1 heights around the last hit).
  // It passes every other test of the colour tier; the walk refuses it.
  const TierOutcome twin = after_a_walk_a_figure_at(560.0);
  EXPECT_FALSE(twin.found.has_value());
  EXPECT_TRUE(twin.last.best_in_gate);
  EXPECT_GE(twin.last.best_peak, RedetectParams{}.rules.colour_tier_relative * 1.0);
  EXPECT_LT(twin.last.best_peak, twin.last.threshold);
  EXPECT_GE(twin.last.colour, RedetectParams{}.rules.colour_tier_colour * twin.last.colour_level);
  EXPECT_FALSE(twin.last.on_walk);
  EXPECT_FALSE(twin.last.colour_tier);
}

// A camera with fx 300 px on 640-column and fy 300 px on 240-row frames:
// a 100 px person 1.7 m tall stands 5.1 m ahead, one at image x 20 (300 px
// left of the centre) as far to the left.
constexpr DepthModel kBearings{300.0, 240.0, 1.7, 300.0, 640.0};

TEST(RedetectorGround, a_box_stands_on_the_ground_ahead_and_beside_by_its_bearing) {
  testing::Rig rig{ncc_params()};
  const cv::Size frame{640, 240};
  const core::Box centred = core::Box::from_center({320.0, 120.0}, 40.0, 100.0);
  EXPECT_FALSE(rig.rd.ground_of(centred, frame, 0.0, {}).has_value());  // no depth model
  rig.rd.set_depth_model(kBearings);
  const auto ahead = rig.rd.ground_of(centred, frame, 0.0, {1.0, 2.0});
  ASSERT_TRUE(ahead.has_value());
  EXPECT_NEAR(ahead->x_m, 1.0 + 5.1, 1e-9);
  EXPECT_NEAR(ahead->y_m, 2.0, 1e-9);
  const core::Box left = core::Box::from_center({20.0, 120.0}, 40.0, 100.0);
  const auto beside = rig.rd.ground_of(left, frame, 0.0, {});
  ASSERT_TRUE(beside.has_value());
  EXPECT_NEAR(beside->x_m, 5.1, 1e-9);
  EXPECT_NEAR(beside->y_m, 5.1, 1e-9);
  // Turned a quarter left (heading as fx x rad): ahead is +y, left is -x.
  const auto turned = rig.rd.ground_of(left, frame, 300.0 * std::numbers::pi / 2.0, {});
  ASSERT_TRUE(turned.has_value());
  EXPECT_NEAR(turned->x_m, -5.1, 1e-9);
  EXPECT_NEAR(turned->y_m, 5.1, 1e-9);
  // Frames twice the size: the same place.
  const core::Box doubled = core::Box::from_center({40.0, 240.0}, 80.0, 200.0);
  const auto same = rig.rd.ground_of(doubled, {1280, 480}, 0.0, {});
  ASSERT_TRUE(same.has_value());
  EXPECT_NEAR(same->x_m, 5.1, 1e-9);
  EXPECT_NEAR(same->y_m, 5.1, 1e-9);
  EXPECT_THROW(rig.rd.set_depth_model({300.0, 240.0, 1.7, 300.0, 0.0}), std::invalid_argument);
}

/// The target in red and blue walks left at 3 px per frame (1.5 m/s at
/// 5.1 m with kBearings), found by the people detector on every presence
/// check, out of the image (the robot standing: heading and travel 0). 4 s later a figure in its clothes in a
/// new pose (only the colour tier can adopt it) stands at `x`. Returns what 30 passes adopted.
/// The target of after_walking_out_left_a_figure_at(), tracked out of the image on `rig`; returns it.
Figure walk_out_left_on_the_ground(testing::Rig& rig, const Scene& scene) {
  Figure target{testing::dressed_figure(40, 100, 11, {30, 30, 200}, {200, 60, 30}), {400, 120}};
  rig.rd.set_depth_model(kBearings);
  EXPECT_TRUE(rig.start(scene.render({target}), target.box()));
  LossVerdict v;
  for (int f = 1; f < 600 && !v.lost; ++f) {
    target.center.x_px -= 3.0;
    rig.detector.visible = {target};
    const cv::Mat frame = scene.render({target});
    v = rig.rd.on_tracking(frame, rig.tracker.update(frame), f / kFps, 0.0, 0.0);
  }
  EXPECT_TRUE(v.lost);
  EXPECT_NE(v.cause, LossCause::kNoPerson);  // lost on the response at the edge: no walk's gate
  EXPECT_TRUE(rig.rd.ground_walk().has_value());
  return target;
}

TierOutcome after_walking_out_left_a_figure_at(double x, double walk_back_m) {
  Scene scene{640, 240, 3};
  RedetectParams params = ncc_params();
  params.rules.walk_back_m = walk_back_m;
  testing::Rig rig{params};
  const Figure target = walk_out_left_on_the_ground(rig, scene);
  return searched_with_alone_in_view(rig, scene, in_a_new_pose(target, {x, 120.0}), 4.0);
}

TEST(RedetectorWalkBack, a_twin_behind_the_target_against_her_walk_is_not_adopted_on_her_clothes) {
  // Back where she left (x 40) in a new pose: the colour tier adopts her.
  const TierOutcome back = after_walking_out_left_a_figure_at(40.0, RuleParams{}.walk_back_m);
  ASSERT_TRUE(back.found.has_value());
  EXPECT_LE(core::center_distance_px(*back.found, back.figure), 20.0);
  EXPECT_TRUE(back.last.colour_tier);
  EXPECT_FALSE(back.last.against_walk);
  // The same figure at x 560, where she came from: some 9 m behind her last
  // place on the ground against her walk, inside the rule-1 gate (5 heights
  // 4 s after the loss), in her clothes, answering the memory as weakly as
  // she does back. Refused.
  const TierOutcome twin = after_walking_out_left_a_figure_at(560.0, RuleParams{}.walk_back_m);
  EXPECT_FALSE(twin.found.has_value());
  EXPECT_TRUE(twin.last.best_in_gate);
  EXPECT_TRUE(twin.last.against_walk);
  EXPECT_GE(twin.last.colour, RedetectParams{}.rules.colour_tier_colour * twin.last.colour_level);
  EXPECT_FALSE(twin.last.colour_tier);
  // Without the rule (walk_back_m 0) she is adopted there: the walk is what refuses her.
  const TierOutcome without = after_walking_out_left_a_figure_at(560.0, 0.0);
  ASSERT_TRUE(without.found.has_value());
  EXPECT_TRUE(without.last.colour_tier);
}

/// The same walk out on the left (her walk 1.5 m/s to the robot's left, +y);
/// 4 s later a figure in her clothes in a new pose starts at `x` and moves
/// `dx_px` a pass (30 passes a second: 1 px a pass is 0.51 m/s to the side at
/// 5.1 m ahead; positive: to the right, against her walk). Returns what 45
/// passes adopted, and whether a pass refused it on its motion.
struct MotionOutcome {
  TierOutcome tier;
  bool refused_on_motion = false;
  double along_m_s = 0.0;  ///< the motion's component along her walk when judged
  int passes = 0;          ///< the passes searched (the one that adopted included)
};
MotionOutcome after_walking_out_left_a_figure_moving(double x, double dx_px, double walk_confirm_s) {
  Scene scene{640, 240, 3};
  RedetectParams params = ncc_params();
  params.rules.walk_confirm_s = walk_confirm_s;
  testing::Rig rig{params};
  const Figure target = walk_out_left_on_the_ground(rig, scene);
  Figure figure = in_a_new_pose(target, {x, 120.0});
  MotionOutcome out;
  for (int i = 0; i < 45 && !out.tier.found; ++i) {
    rig.detector.visible = {figure};
    out.tier.figure = figure.box();
    out.tier.found = rig.rd.search(scene.render({figure}), 4.0 + i / kFps);
    out.tier.last = rig.rd.last_pass();
    if (out.tier.last.motion_span_s >= walk_confirm_s && walk_confirm_s > 0.0)
      out.along_m_s = out.tier.last.motion_along_m_s;
    out.refused_on_motion = out.refused_on_motion || out.tier.last.against_motion;
    out.passes = i + 1;
    figure.center.x_px += dx_px;
  }
  return out;
}

TEST(RedetectorWalkMotion, a_twin_crossing_the_view_against_her_walk_is_not_adopted_on_her_clothes) {
  const double span = RuleParams{}.walk_confirm_s;
  // The twin in her clothes and new pose where she left, walking right at
  // 1.5 px a pass (0.77 m/s) against her walk: refused on its motion. Seen
  // 43-46 deg off the axis, only its motion across the line of sight counts
  // (0.77 x cos 45 deg), and of that the part along her walk (x cos 45 deg
  // again): about -0.4 m/s.
  const MotionOutcome twin = after_walking_out_left_a_figure_moving(40.0, 1.5, span);
  EXPECT_FALSE(twin.tier.found.has_value());
  EXPECT_TRUE(twin.refused_on_motion);
  EXPECT_LT(twin.along_m_s, -0.3);
  EXPECT_GT(twin.along_m_s, -0.5);
  // Without the rule the same twin is adopted on the colour tier, after the plain count.
  const MotionOutcome without = after_walking_out_left_a_figure_moving(40.0, 1.5, 0.0);
  ASSERT_TRUE(without.tier.found.has_value());
  EXPECT_TRUE(without.tier.last.colour_tier);
  EXPECT_FALSE(without.refused_on_motion);
}

TEST(RedetectorWalkMotion, she_walking_on_her_way_or_standing_is_adopted_after_half_a_second) {
  const double span = RuleParams{}.walk_confirm_s;
  // Walking on to the left, slower than before (0.77 of her 1.5 m/s).
  const MotionOutcome on = after_walking_out_left_a_figure_moving(100.0, -1.5, span);
  ASSERT_TRUE(on.tier.found.has_value());
  EXPECT_LE(core::center_distance_px(*on.tier.found, on.tier.figure), 20.0);
  EXPECT_FALSE(on.refused_on_motion);
  EXPECT_GT(on.along_m_s, 0.3);
  EXPECT_GE(on.tier.last.motion_span_s, span);
  // Stopped where she left.
  const MotionOutcome stopped = after_walking_out_left_a_figure_moving(40.0, 0.0, span);
  ASSERT_TRUE(stopped.tier.found.has_value());
  EXPECT_FALSE(stopped.refused_on_motion);
  EXPECT_NEAR(stopped.along_m_s, 0.0, 0.1);
  // The confirmation took the span: 15 passes more than the plain count's.
  const MotionOutcome plain = after_walking_out_left_a_figure_moving(40.0, 0.0, 0.0);
  ASSERT_TRUE(plain.tier.found.has_value());
  EXPECT_GE(stopped.tier.last.motion_span_s, span);
  EXPECT_GE(stopped.passes, plain.passes + 11);
}

/// The robot follows the target (red and blue) 5.1 m ahead of it at 1.5
/// m/s (kBearings; the box stays 100 px tall at the centre, the odometry's
/// travel grows 0.05 m a frame: her walk is +x on the ground), the people
/// detector finding her. She is then hidden (the robot stops) until the
/// re-detector declares her lost. 4 s later the search has driven `drove_m`
/// toward her last place, and she stands there, in a new pose (only the colour
/// tier can adopt her), her box as tall as 5.1 m - drove_m away makes it.
/// `give_travel`: the search is told the travel. Returns what 45 passes adopted.
TierOutcome searched_after_driving_toward_her(double drove_m, bool give_travel) {
  Scene scene{640, 240, 3};
  Figure target{testing::dressed_figure(40, 100, 11, {30, 30, 200}, {200, 60, 30}), {320, 120}};
  testing::Rig rig{ncc_params()};
  rig.rd.set_depth_model(kBearings);
  const cv::Mat seen = scene.render({target});
  EXPECT_TRUE(rig.start(seen, target.box()));
  rig.detector.visible = {target};
  double travel = 0.0;
  int f = 1;
  for (; f <= 60; ++f) {
    travel += 0.05;
    EXPECT_FALSE(rig.rd.on_tracking(seen, rig.tracker.update(seen), f / kFps, 0.0, travel).lost);
  }
  EXPECT_TRUE(rig.rd.ground_walk().has_value());
  rig.detector.visible.clear();
  const cv::Mat hidden = scene.render({});
  LossVerdict v;
  for (; f < 200 && !v.lost; ++f)
    v = rig.rd.on_tracking(hidden, rig.tracker.update(hidden), f / kFps, 0.0, travel);
  EXPECT_TRUE(v.lost);
  const double scale = 5.1 / (5.1 - drove_m);
  Figure back = in_a_new_pose(target, target.center);
  cv::resize(back.texture.clone(), back.texture, cv::Size(), scale, scale, cv::INTER_LINEAR);
  rig.detector.visible = {back};
  const cv::Mat frame = scene.render({back});
  TierOutcome out;
  out.figure = back.box();
  for (int i = 0; i < 45 && !out.found; ++i) {
    out.found = rig.rd.search(frame, 4.0 + i / kFps, 0.0,
                              give_travel ? std::optional<double>(travel + drove_m) : std::nullopt);
    out.last = rig.rd.last_pass();
  }
  return out;
}

TEST(RedetectorTravel, she_found_at_her_last_place_after_the_search_drove_toward_it_is_adopted) {
  // The search drove 2.5 m toward her last place: seen from there she
  // stands where she was lost, on her walk (0.3 m ahead of her last
  // presence hit's place: the checks are 0.25 s apart). Adopted on her clothes.
  const TierOutcome told = searched_after_driving_toward_her(2.5, true);
  ASSERT_TRUE(told.found.has_value());
  EXPECT_LE(core::center_distance_px(*told.found, told.figure), 20.0);
  EXPECT_TRUE(told.last.colour_tier);
  EXPECT_NEAR(told.last.walk_along_m, 0.3, 0.3);
  // Not told the travel, the search places her from where the robot was at
  // the loss: 2.2 m behind her last place against her walk (beyond the 1 m
  // + 0.25 x 2.6 m margin), refused. (After 2 m: 1.71 m behind against a
  // 1.77 m margin, and adopted.)
  const TierOutcome untold = searched_after_driving_toward_her(2.5, false);
  EXPECT_FALSE(untold.found.has_value());
  EXPECT_TRUE(untold.last.against_walk);
  EXPECT_NEAR(untold.last.walk_along_m, -2.2, 0.3);
}

/// Who walked beside the target while it was tracked (rules.rule2_by_clothes).
enum class Double {
  kOtherClothes,   ///< its shading, in a green shirt and grey trousers of the same grey levels
  kTargetClothes,  ///< its shading and its clothes: a look-alike the colours cannot tell
};

/// The target (red shirt, blue trousers) is tracked walking out on the left
/// with the presence check on and a double walking 45 px to its right,
/// drawn behind it: its shading is the target's, so the NCC memory answers
/// it as high as the target (as the PETS09 walker answered the KCF memory
/// above the returning target). Then the target stands at x 40 in a new
/// pose (the memory answers it about 0.65) while the double stands at x
/// 200; the detector finds both. Returns what 30 passes adopted.
TierOutcome target_back_with_its_double_in_view(Double clothes, bool rule2_by_clothes) {
  Scene scene{320, 240, 3};
  const cv::Vec3b red_shirt(30, 30, 200);
  const cv::Vec3b blue_trousers(200, 60, 30);
  Figure target{testing::dressed_figure(40, 100, 11, red_shirt, blue_trousers), {160, 120}};
  // Green (grey 0.587 x 138 = 81) and grey (67): the grey levels of red
  // (0.299 x 200 + 0.587 x 30 + 0.114 x 30 = 81) and blue (67).
  Figure double_{clothes == Double::kOtherClothes
                     ? testing::dressed_figure(40, 100, 11, {0, 138, 0}, {67, 67, 67})
                     : target.texture.clone(),
                 {205, 120}};
  RedetectParams params = ncc_params();
  params.rules.rule2_by_clothes = rule2_by_clothes;
  testing::Rig rig{params};
  EXPECT_TRUE(walk_out_beside(rig, scene, target, double_));
  // The memory answered the double in view as high as the target.
  EXPECT_GE(rig.rd.memory_impostor_level(), 0.9);
  double_.center = {200.0, 120.0};
  return searched_with_in_view(rig, scene, in_a_new_pose(target, {40.0, 120.0}), {double_}, 0.2);
}

TEST(RedetectorRule2ByClothes, target_back_beside_a_double_in_other_clothes_is_reacquired) {
  // The double in other clothes answers the memory about 1 (its shading is
  // the target's) in view and in every pass, the target in its new pose
  // 0.65: rule 2 refuses both, nothing can be told apart by the memory
  // (control: rule2_by_clothes off). The clothes tell them apart: the
  // double's are not the target's, the returning target's are (the colour
  // tier), so the target is judged against rivals in its clothes only.
  const TierOutcome off = target_back_with_its_double_in_view(Double::kOtherClothes, false);
  EXPECT_FALSE(off.found.has_value());
  const TierOutcome on = target_back_with_its_double_in_view(Double::kOtherClothes, true);
  ASSERT_TRUE(on.found.has_value());
  EXPECT_LE(core::center_distance_px(*on.found, on.figure), 20.0);
  EXPECT_TRUE(on.last.colour_tier);
  EXPECT_TRUE(on.last.by_clothes);
}

TEST(RedetectorRule2ByClothes, double_in_the_target_clothes_still_blocks_the_target) {
  // The same double in the target's clothes: its colours cannot tell it
  // from the target, its answers stay every candidate's bar, and neither the
  // double nor the returning target is adopted (the target is unique).
  const TierOutcome twin = target_back_with_its_double_in_view(Double::kTargetClothes, true);
  EXPECT_FALSE(twin.found.has_value());
}

/// The target (red shirt, blue trousers) is tracked walking out on the left
/// alone; once it is lost it stands back at x 40 in its own pose (the memory
/// answers it about 1: strict rule 3) while a double in other clothes with
/// its shading, never seen while tracking, stands at x 110 (the memory
/// answers it about 1 too). Returns what 30 passes adopted.
TierOutcome target_back_in_its_pose_as_a_double_arrives(bool rule2_by_clothes) {
  Scene scene{320, 240, 3};
  Figure target{testing::dressed_figure(40, 100, 11, {30, 30, 200}, {200, 60, 30}), {160, 120}};
  const Figure double_{testing::dressed_figure(40, 100, 11, {0, 138, 0}, {67, 67, 67}), {110, 120}};
  RedetectParams params = ncc_params();
  params.rules.rule2_by_clothes = rule2_by_clothes;
  testing::Rig rig{params};
  EXPECT_GT(walk_until_lost(scene, target, rig.tracker, rig.rd), 0);
  return searched_with_in_view(rig, scene, Figure{target.texture, {40.0, 120.0}}, {double_}, 0.2);
}

TEST(RedetectorRule2ByClothes, target_back_in_its_own_pose_beside_a_double_in_other_clothes_is_reacquired) {
  // Strict rule 3 holds for the target (its own pose), but the double answers
  // the memory as high: rule 2 refuses both on the memory alone (control:
  // rule2_by_clothes off). The clothes vouch for the target as they do for
  // it in a new pose on the colour tier (target_back_beside_a_double_in_
  // other_clothes_is_reacquired): the stronger evidence under the memory is
  // judged by the clothes too, not refused where the weaker is adopted.
  const TierOutcome off = target_back_in_its_pose_as_a_double_arrives(false);
  EXPECT_FALSE(off.found.has_value());
  const TierOutcome on = target_back_in_its_pose_as_a_double_arrives(true);
  ASSERT_TRUE(on.found.has_value());
  EXPECT_LE(core::center_distance_px(*on.found, on.figure), 20.0);
  EXPECT_FALSE(on.last.colour_tier);  // strict rule 3
  EXPECT_TRUE(on.last.by_clothes);
}

TEST(RedetectorRule2ByClothes, double_in_other_clothes_alone_is_not_adopted) {
  // The double in other clothes comes back alone where the target left:
  // strict rule 3 still holds it to the memory's answer to it in view (its
  // own), and the colour tier refuses its clothes.
  Scene scene{320, 240, 3};
  Figure target{testing::dressed_figure(40, 100, 11, {30, 30, 200}, {200, 60, 30}), {160, 120}};
  Figure double_{testing::dressed_figure(40, 100, 11, {0, 138, 0}, {67, 67, 67}), {205, 120}};
  testing::Rig rig{ncc_params()};
  EXPECT_TRUE(walk_out_beside(rig, scene, target, double_));
  const TierOutcome alone =
      searched_with_alone_in_view(rig, scene, Figure{double_.texture, {40.0, 120.0}}, 0.2);
  EXPECT_FALSE(alone.found.has_value());
}

// The impostor tier is off by default (rules.impostor_probes = 0, see its
// doc string for the measurement); these tests switch it on (2 probes).
TEST(RedetectorImpostorTier, target_back_in_a_new_pose_beside_a_kit_mate_is_reacquired) {
  // A kit-mate stood in view while the target was tracked: its colours are
  // among the hard negatives, so the colour tier refuses the returning
  // target (as alike to a patch seen in view as to itself), and strict
  // rule 3 refuses its new pose.
  const double tier = RedetectParams{}.rules.colour_tier_relative;
  const TierOutcome without = returns_in_a_new_pose(tier, Beside::kKitMate, 0);
  EXPECT_FALSE(without.found.has_value());
  EXPECT_GE(without.last.context, without.last.colour - 0.01);
  // But the reference answers the kit-mate (its pattern mirrored) far below
  // the target in its new pose (NCC about 0.65, the shirt unchanged): with
  // the impostor tier the target is re-acquired.
  const TierOutcome with = returns_in_a_new_pose(tier, Beside::kKitMate, 2);
  ASSERT_TRUE(with.found.has_value());
  EXPECT_LE(core::center_distance_px(*with.found, with.figure), 20.0);
}

TEST(RedetectorImpostorTier, figure_the_reference_answered_while_tracking_is_not_adopted) {
  // The twin in the new pose stood in view while the target was tracked:
  // the reference answered it as it answers the returning figure, so the
  // impostor tier's bar (unique_ratio x that answer) is out of reach.
  const TierOutcome seen =
      returns_in_a_new_pose(RedetectParams{}.rules.colour_tier_relative, Beside::kTwin, 2);
  EXPECT_FALSE(seen.found.has_value());
  EXPECT_FALSE(seen.last.impostor_tier);
}

/// The memory drifted onto a stranger while the tracker still reported
/// confidence (it slid from the target onto a passer-by): every ring
/// snapshot is the stranger. Only the reference (the first snapshot, the
/// person chosen at the start) still knows the target.
bool adopts_stranger_after_drift(bool check_reference) {
  Scene scene{320, 240, 3};
  Figure target{textured_figure(40, 100, 11), {160, 120}};
  Figure stranger{textured_figure(40, 100, 22), {100, 120}};
  RedetectParams params = ncc_params();
  params.rules.check_reference = check_reference;
  testing::Rig rig{params};
  const cv::Mat first = scene.render({target});
  EXPECT_TRUE(rig.start(first, target.box()));
  // 50 frames on the target (the reference learns its level on him) ...
  for (int i = 0; i < 50; ++i) EXPECT_FALSE(rig.track(first).lost);
  const cv::Mat crowd = scene.render({stranger});
  EXPECT_TRUE(rig.tracker.init(crowd, stranger.box()));  // the live model and box slide onto him
  // ... then 45 confident frames on the stranger: 9 snapshots, the ring of 8 is all stranger.
  for (int i = 0; i < 45; ++i) EXPECT_FALSE(rig.track(crowd).lost);
  rig.rd.declare_lost(crowd.size());
  rig.detector.visible = {stranger};
  for (int i = 0; i < 30; ++i) {
    if (rig.rd.search(crowd, i / kFps).has_value()) return true;
  }
  return false;
}

TEST(RedetectorReference, a_stranger_the_memory_drifted_onto_is_not_adopted_under_the_reference) {
  EXPECT_FALSE(adopts_stranger_after_drift(true));
  // The control: without the reference check the drifted memory adopts him,
  // so the check above is what refused.
  EXPECT_TRUE(adopts_stranger_after_drift(false));
}

}  // namespace
}  // namespace followd::redetect
