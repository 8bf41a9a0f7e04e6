// SPDX-License-Identifier: Apache-2.0
// The presence check of the tracked box (redetect/presence_check.hpp): a lock
// on background is declared lost (no_person) after the configured absence
// once the person was seen, a tracked person is not, a target the detector
// never sees is never judged; on scripted detections and on OTB frames with
// OpenCV's HOG.
#include <algorithm>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../redetect/fakes.hpp"
#include "redetect/detector.hpp"
#include "redetect/fixed_cost_model.hpp"
#include "redetect/kcf_appearance.hpp"
#include "redetect/presence_check.hpp"
#include "redetect/redetector.hpp"
#include "sequence.hpp"
#include "track/kcf_tracker.hpp"

namespace followd::redetect {
namespace {

constexpr double kFps = 30.0;
const cv::Mat kFrame(240, 320, CV_8UC3, cv::Scalar::all(90));
const core::Box kBox{100, 60, 40, 100};

/// Returns `people` on every call (after `first_calls_person` calls that
/// find the person on kBox) and remembers what it was asked.
class ScriptedDetector final : public Detector {
 public:
  std::vector<Detection> people;
  int first_calls_person = 0;
  std::vector<int> person_on_calls;  ///< and on these calls (0-based)
  int calls = 0;
  SearchRegion last{};
  void detect(const cv::Mat&, const SearchRegion& region, std::vector<Detection>& out) override {
    last = region;
    const bool person =
        calls < first_calls_person ||
        std::find(person_on_calls.begin(), person_on_calls.end(), calls) != person_on_calls.end();
    ++calls;
    out = person ? std::vector<Detection>{{kBox, 1.0}} : people;
  }
};

/// Finds the person wherever `person` says (nobody when unset).
class PointedDetector final : public Detector {
 public:
  std::optional<core::Box> person;
  void detect(const cv::Mat&, const SearchRegion&, std::vector<Detection>& out) override {
    out.clear();
    if (person) out.push_back({*person, 1.0});
  }
};

/// Appearance memory that stores nothing and answers nothing.
class NullAppearance final : public Appearance {
 public:
  void store(std::size_t, const cv::Mat&, const core::Box&) override {}
  void freeze(std::size_t) override {}
  [[nodiscard]] Probe probe(const cv::Mat&, core::Point2, double) const override { return {}; }
  [[nodiscard]] Probe probe_snapshot(std::size_t, const cv::Mat&, core::Point2, double) const override {
    return {};
  }
  bool resume(const cv::Mat&, const core::Box&) override { return true; }
};

double at(int frame) { return frame / kFps; }

TEST(PresenceCheck, box_slid_onto_background_is_absent_after_misses_times_period) {
  // Defaults: a check every 0.25 s, 24 misses. The first frame (t = 0) starts
  // the clock; check k runs on the first frame at or after 0.25 k s. Check 1
  // finds the person (armed), checks 2..25 nobody: the 24th miss is check 25
  // at 6.25 s, the first frame at or after it is 187.5 -> frame 188 at 30 fps.
  const LossParams p;
  ASSERT_DOUBLE_EQ(p.presence_period_s * static_cast<double>(p.presence_misses), 6.0);
  ScriptedDetector detector;
  detector.first_calls_person = 1;
  PresenceCheck presence(p, detector);
  int absent_at = -1;
  for (int f = 0; f <= 240 && absent_at < 0; ++f) {
    if (presence.update(kFrame, kBox, at(f)).absent) absent_at = f;
  }
  EXPECT_TRUE(presence.armed());
  EXPECT_EQ(absent_at, 188);
  EXPECT_EQ(detector.calls, 25);
}

TEST(PresenceCheck, box_cut_off_top_and_bottom_needs_the_longest_miss_run) {
  // The person walked up to the robot: the box reaches over both image edges
  // and HOG cannot see a person whose head and feet are both cut off. As
  // above, check 1 finds the person; then misses. Not absent after the 24
  // misses (6.25 s) of a box in the image, only after presence_max_misses =
  // 120: check 121 at 30.25 s, frame 907.5 -> 908.
  const LossParams p;
  ASSERT_EQ(p.presence_max_misses, 120);
  ScriptedDetector detector;
  detector.first_calls_person = 1;
  PresenceCheck presence(p, detector);
  const core::Box tall{100, -20, 120, 300};  // kFrame is 240 rows
  int absent_at = -1;
  for (int f = 0; f <= 1200 && absent_at < 0; ++f) {
    if (presence.update(kFrame, tall, at(f)).absent) absent_at = f;
  }
  EXPECT_EQ(absent_at, 908);
}

TEST(PresenceCheck, target_the_detector_never_found_is_never_judged) {
  // A head box, a crouching surfer, the simulator's figures: no hit since
  // the start, so no evidence the detector could see this target at all.
  ScriptedDetector nobody;
  PresenceCheck presence(LossParams{}, nobody);
  for (int f = 0; f < 1800; ++f) ASSERT_FALSE(presence.update(kFrame, kBox, at(f)).absent) << f;
  EXPECT_FALSE(presence.armed());
  EXPECT_GT(nobody.calls, 200);  // it did look (one check per 0.25 s for 60 s)
}

TEST(PresenceCheck, restart_on_the_same_target_keeps_the_arming_reset_forgets_it) {
  LossParams p;
  p.presence_misses = 2;
  ScriptedDetector detector;
  detector.first_calls_person = 1;
  PresenceCheck presence(p, detector);
  int f = 0;
  for (; !presence.armed(); ++f) (void)presence.update(kFrame, kBox, at(f));
  presence.restart();  // re-detected: the same person, still armed
  EXPECT_TRUE(presence.armed());
  bool absent = false;
  for (; f < 120 && !absent; ++f) absent = presence.update(kFrame, kBox, at(f)).absent;
  EXPECT_TRUE(absent);
  presence.reset();  // a new target
  EXPECT_FALSE(presence.armed());
  for (; f < 600; ++f) EXPECT_FALSE(presence.update(kFrame, kBox, at(f)).absent);
}

TEST(PresenceCheck, a_person_found_ends_the_miss_run) {
  LossParams p;
  p.presence_misses = 4;
  p.presence_max_misses = 4;  // 4 whatever the hit rate
  ScriptedDetector detector;
  PresenceCheck presence(p, detector);
  const auto checks = [&](int n, int& f) {
    for (int done = 0; done < n; ++f) {
      const PresenceVerdict v = presence.update(kFrame, kBox, at(f));
      if (v.checked) ++done;
      if (v.absent) return false;
    }
    return true;
  };
  int f = 0;
  ASSERT_TRUE(checks(3, f));  // three misses: not yet
  EXPECT_EQ(presence.misses(), 3);
  detector.people = {{kBox, 1.0}};
  ASSERT_TRUE(checks(1, f));  // the person: the run ends
  EXPECT_EQ(presence.misses(), 0);
  detector.people.clear();
  EXPECT_TRUE(checks(3, f));
  EXPECT_FALSE(checks(1, f));  // the fourth miss in a row
}

TEST(PresenceCheck, looks_around_the_box_at_its_height_and_never_when_off) {
  LossParams p;
  ScriptedDetector detector;
  PresenceCheck presence(p, detector);
  // margin 0.6 x 100 px = 60 px each side, clipped at the top (60 - 60 = 0)
  // and at the right (140 + 60 = 200 < 320, not clipped).
  const cv::Rect r = presence.region(kBox, kFrame.size());
  EXPECT_EQ(r, cv::Rect(40, 0, 160, 220));
  for (int f = 0; f < 30; ++f) (void)presence.update(kFrame, kBox, at(f));
  EXPECT_EQ(detector.last.roi, r);
  EXPECT_DOUBLE_EQ(detector.last.person_h_px, kBox.h_px);

  p.presence_period_s = 0.0;
  ScriptedDetector unused;
  PresenceCheck off(p, unused);
  for (int f = 0; f < 600; ++f) EXPECT_FALSE(off.update(kFrame, kBox, at(f)).absent);
  EXPECT_EQ(unused.calls, 0);
}

TEST(PresenceCheck, miss_run_needed_grows_as_the_hit_rate_falls_within_its_bounds) {
  // n = ceil(ln 0.001 / ln(1 - rate)) within [24, 120] (defaults).
  const LossParams p;
  EXPECT_EQ(misses_needed(p, 5, 5, p.presence_misses), 24);     // rate 1
  EXPECT_EQ(misses_needed(p, 5, 10, p.presence_misses), 24);    // rate 0.5: 9.97 -> 10, under the floor
  EXPECT_EQ(misses_needed(p, 1, 10, p.presence_misses), 66);    // rate 0.1: 65.6 -> 66
  EXPECT_EQ(misses_needed(p, 1, 100, p.presence_misses), 120);  // rate 0.01: 687, bounded
  EXPECT_EQ(misses_needed(p, 0, 0, p.presence_misses), 120);    // never found: the bound (unarmed anyway)
}

TEST(PresenceCheck, target_found_once_in_30_checks_is_not_absent_after_24_misses_but_after_the_bound) {
  // The simulator's quick scenario: the figure found rarely, then missed
  // for longer than 24 checks in full view. One hit, on check 30 (call 29):
  // rate 1/30, needs ln 0.001 / ln(29/30) = 204 misses, bounded to 120. The
  // 120th miss is check 150 at 37.5 s: frame 1125 at 30 fps. (A fixed 24
  // declared it at check 54, 13.5 s, frame 405.)
  ScriptedDetector detector;
  detector.person_on_calls = {29};
  PresenceCheck presence(LossParams{}, detector);
  int absent_at = -1;
  for (int f = 0; f <= 1500 && absent_at < 0; ++f) {
    if (presence.update(kFrame, kBox, at(f)).absent) absent_at = f;
  }
  EXPECT_DOUBLE_EQ(presence.hit_rate(), 1.0 / 30.0);
  EXPECT_EQ(absent_at, 1125);
  EXPECT_EQ(detector.calls, 150);
}

/// Charges 1 ms per thousand region pixels for a detector call.
class PixelCost final : public PassCostModel {
 public:
  [[nodiscard]] double probe_ms() const override { return 0.0; }
  [[nodiscard]] double detect_ms(const SearchRegion& r) const override { return 1e-3 * r.roi.area(); }
};

TEST(PresenceCheck, region_shrinks_to_fit_the_budget_and_a_check_that_cannot_fit_is_skipped) {
  // kBox 40 x 100 at (100, 60) in 320 x 240. Margins tried: 0.6 (region
  // 160 x 220 = 35.2 ms), 0.48 (136 x 196 = 26.7 ms), 0.384 (x 61.6..178.4
  // -> 61..179, y 21.6..198.4 -> 21..199: 118 x 178 = 21.0 ms): the first
  // that fits 25 ms. The least margin 0.2 (80 x 140 = 11.2 ms) does not fit 10 ms.
  const PixelCost cost;
  LossParams p;
  p.presence_budget_ms = 25.0;
  ScriptedDetector detector;
  PresenceCheck presence(p, detector);
  presence.set_cost_model(&cost);
  for (int f = 0; f < 30; ++f) (void)presence.update(kFrame, kBox, at(f));
  EXPECT_EQ(detector.calls, 3);
  EXPECT_EQ(detector.last.roi, cv::Rect(61, 21, 118, 178));

  p.presence_budget_ms = 10.0;
  ScriptedDetector unused;
  unused.first_calls_person = 1000;
  PresenceCheck slow(p, unused);
  slow.set_cost_model(&cost);
  int skipped = 0;
  for (int f = 0; f < 30; ++f) skipped += slow.update(kFrame, kBox, at(f)).skipped ? 1 : 0;
  EXPECT_EQ(unused.calls, 0);
  EXPECT_EQ(skipped, 3);
  EXPECT_EQ(slow.skipped(), 3);
  EXPECT_FALSE(slow.armed());
}

TEST(PresenceCheck, person_in_a_loose_box_or_a_box_on_the_head_counts_but_a_neighbour_does_not) {
  ScriptedDetector unused;
  const PresenceCheck presence(LossParams{}, unused);
  const core::Box person{100, 60, 40, 100};
  // Track box 1.3x the person, around it: the whole person is inside (1.0 >= 0.5).
  EXPECT_TRUE(presence.covers({94, 45, 52, 130}, {{person, 1.0}}));
  // Track box on the head (top 20 px): wholly inside the person.
  EXPECT_TRUE(presence.covers({110, 60, 20, 20}, {{person, 1.0}}));
  // Track box beside the person sharing 10 of 40 px of width: 0.25 < 0.5.
  EXPECT_FALSE(presence.covers({130, 60, 40, 100}, {{person, 1.0}}));
  EXPECT_FALSE(presence.covers(person, {}));
}

RedetectParams redetect_params() {
  RedetectParams p;
  p.loss.warmup_frames = 0;
  return p;
}

TEST(RedetectorPresence, lock_on_background_is_lost_with_no_person) {
  ScriptedDetector detector;
  detector.first_calls_person = 1;
  NullAppearance appearance;
  Redetector rd(redetect_params(), detector, appearance);
  rd.start(kFrame, kBox);
  // A tracker answering strongly on every frame (peak 0.6, PSR 12): only the
  // presence check can call it. Expected at frame 188 (6.25 s, see above).
  const track::TrackResult strong{kBox, 0.6, 12.0, false};
  int lost_at = -1;
  for (int f = 0; f <= 240 && lost_at < 0; ++f) {
    const LossVerdict v = rd.on_tracking(kFrame, strong, at(f));
    if (v.lost) {
      EXPECT_EQ(v.cause, LossCause::kNoPerson);
      lost_at = f;
    }
  }
  EXPECT_EQ(lost_at, 188);
  EXPECT_TRUE(rd.lost());
}

TEST(RedetectorPresence, without_a_clock_only_the_response_decides) {
  ScriptedDetector nobody;
  NullAppearance appearance;
  Redetector rd(redetect_params(), nobody, appearance);
  rd.start(kFrame, kBox);
  const track::TrackResult strong{kBox, 0.6, 12.0, false};
  for (int f = 0; f < 600; ++f) EXPECT_FALSE(rd.on_tracking(kFrame, strong).lost);
  EXPECT_EQ(nobody.calls, 0);
}

TEST(RedetectorPresence, search_side_after_no_person_is_the_targets_scene_motion_at_the_last_hit) {
  // The robot turns left after a person walking left: 1 px of scene shift a
  // frame, the box still in the image at centre 160 of 320, the person on it
  // until frame 60. Then the robot stops turning and the box, on an
  // occluder, drifts right 0.5 px a frame to centre 180 (frame 100) and
  // stays there until no_person. The box's own motion and place at the loss
  // say right (the long walk at 175.8 s and the pillar scenario turned
  // right); the person was last seen moving left in the scene (-1 px a
  // frame) near the middle: left.
  PointedDetector detector;
  NullAppearance appearance;
  Redetector rd(redetect_params(), detector, appearance);
  const core::Box centred{140, 60, 40, 100};
  rd.start(kFrame, centred);
  LossVerdict v;
  for (int f = 0; f <= 400 && !v.lost; ++f) {
    core::Box box = centred;
    box.x_px += 0.5 * std::clamp(f - 60, 0, 40);
    detector.person.reset();
    if (f < 60) detector.person = box;
    v = rd.on_tracking(kFrame, {box, 0.6, 12.0, false}, at(f), std::min(f, 60));
  }
  ASSERT_TRUE(v.lost);
  ASSERT_EQ(v.cause, LossCause::kNoPerson);
  EXPECT_EQ(rd.search_side(), core::Side::kLeft);
}

TEST(RedetectorPresence, memory_after_no_person_is_from_before_the_last_hit) {
  // The box grows 0.1 px a frame, so its height tells the frame a snapshot
  // was taken on: h = 100 + 0.1 f. The only hit is the first check (frame 8,
  // t >= 0.25 s); no_person comes at frame 188 (see above). Every snapshot
  // after frame 8 was taken with the box (in the long walk) on background:
  // the frozen one must be from frame 8 or before. (The plain freeze takes
  // one about 2 snapshots before the loss, h ~ 118.)
  ScriptedDetector detector;
  detector.first_calls_person = 1;
  NullAppearance appearance;
  Redetector rd(redetect_params(), detector, appearance);
  const auto box_at = [](int f) { return core::Box{100, 60, 40, 100 + 0.1 * f}; };
  rd.start(kFrame, box_at(0));
  int lost_at = -1;
  for (int f = 0; f <= 240 && lost_at < 0; ++f) {
    const LossVerdict v = rd.on_tracking(kFrame, {box_at(f), 0.6, 12.0, false}, at(f));
    if (v.lost) {
      ASSERT_EQ(v.cause, LossCause::kNoPerson);
      lost_at = f;
    }
  }
  ASSERT_EQ(lost_at, 188);
  ASSERT_TRUE(rd.memory().frozen_box().has_value());
  const double frozen_frame = (rd.memory().frozen_box()->h_px - 100.0) / 0.1;
  EXPECT_LE(frozen_frame, 8.0 + 1e-6);
}

/// A person walks right 1 px a frame with the box on them (the detector
/// finds them) until frame 60, where an occluder takes the box: from then on
/// the box moves `px_after_stop` a frame in the image and the detector finds
/// nobody on it. `ego(f)` is the robot's odometry on frame f (nullopt:
/// none); `found_again_on_check`: a check (1-based) after the stop that
/// finds a person on the box (0: none). The first frame on which the check
/// declares the target absent (-1: none by frame 400).
template <typename Ego>
int absent_after_stop(Ego ego, double px_after_stop = 0.0, int found_again_on_check = 0) {
  PointedDetector detector;
  PresenceCheck presence(LossParams{}, detector);
  int checks_after_stop = 0;
  for (int f = 0; f <= 400; ++f) {
    core::Box box = kBox;
    box.x_px += std::min(f, 60) + px_after_stop * std::max(0, f - 60);
    detector.person.reset();
    if (f < 60 || checks_after_stop + 1 == found_again_on_check) detector.person = box;
    const PresenceVerdict v = presence.update(kFrame, box, at(f), ego(f));
    if (v.checked && f >= 60) ++checks_after_stop;
    if (v.absent) return f;
  }
  return -1;
}

std::optional<EgoMotion> robot_still(int /*frame*/) { return EgoMotion{0.0, 0.0}; }

TEST(PresenceCheckStall, box_stopped_on_something_still_with_the_robot_still_is_absent_after_stall_misses) {
  // Check k runs on the first frame at or after 0.25 k s (frame ceil(7.5 k)).
  // Checks 1-7 (frames 8..53) find the person: hit rate 1. The still span
  // starts where the box last moved more than stall_shift_heights (0.1 x 100
  // px) from the span's start: spans start at frames 0, 11, 22, 33, 44, 55,
  // and the one from 55 (1.833 s) holds (the box stops at x + 60). It
  // stalls 1 s later (frame 85) with no hit in it (the last was frame 53).
  // Misses from check 8 (frame 60): the 8th (stall_misses) is check 15 on
  // frame ceil(112.5) = 113. Without odometry, the 24th (presence_misses)
  // is check 31 on frame ceil(232.5) = 233.
  const LossParams p;
  ASSERT_EQ(p.stall_misses, 8);
  ASSERT_DOUBLE_EQ(p.stall_s, 1.0);
  EXPECT_EQ(absent_after_stop(robot_still), 113);
  EXPECT_EQ(absent_after_stop([](int) { return std::optional<EgoMotion>(); }), 233);
}

TEST(PresenceCheckStall, robot_turning_keeps_a_still_thing_still_in_the_scene) {
  // From frame 60 the box moves right 0.5 px a frame in the image. With the
  // robot turning left by 0.5 px of scene shift a frame that is a still
  // thing: 113 as above. With no turn it is a box on something moving: a
  // span lasts 20 frames (10 px), never 1 s: 233.
  const auto turning = [](int f) {
    return std::optional<EgoMotion>(EgoMotion{0.5 * std::max(0, f - 60), 0.0});
  };
  EXPECT_EQ(absent_after_stop(turning, 0.5), 113);
  EXPECT_EQ(absent_after_stop(robot_still, 0.5), 233);
}

TEST(PresenceCheckStall, box_still_in_the_image_while_the_robot_drives_is_a_target_walking_with_it) {
  // 0.02 m a frame (0.6 m/s): the span restarts every 3 frames, never stalls.
  const auto driving = [](int f) { return std::optional<EgoMotion>(EgoMotion{0.0, 0.02 * f}); };
  EXPECT_EQ(absent_after_stop(driving), 233);
}

TEST(PresenceCheckStall, a_hit_on_the_still_box_restarts_the_stall) {
  // The last hit as the box stops (the corner scenario: the box slid onto
  // the wall right after it): check 8, the first after the stop (frame 60,
  // 2.0 s), finds the person. Stalled 1 s later (frame 90); misses from
  // check 9: the 8th is check 16, frame 120. A person who pauses and is
  // found on the still box by check 12 (frame 90, 3.0 s): stalled from
  // 4.0 s, the 8th miss after the hit is check 20, frame 150. (With a hit
  // ending a span's stall for good both needed 24 misses: frames 240, 270.)
  EXPECT_EQ(absent_after_stop(robot_still, 0.0, 1), 120);
  EXPECT_EQ(absent_after_stop(robot_still, 0.0, 5), 150);
}

/// A textured figure the tracker holds while the people detector is told
/// whether it is a person: a person first, then "nobody" (what a lock on a
/// poster or a wall looks like to the presence check), until no_person.
class AfterNoPerson : public ::testing::Test {
 protected:
  testing::Scene scene{320, 240, 3};
  testing::Figure figure{testing::textured_figure(40, 100, 11), {160, 120}};
  testing::NccTracker tracker;
  testing::OracleDetector detector;
  cv::Mat frame = scene.render({figure});
  std::unique_ptr<Redetector> rd;

  void SetUp() override {
    const RedetectParams p = testing::ncc_params();
    rd = std::make_unique<Redetector>(p, detector, tracker);
    ASSERT_TRUE(tracker.init(frame, figure.box()));
    rd->start(frame, figure.box());
    detector.visible = {figure};
    int f = 1;
    for (; f <= 30; ++f) ASSERT_FALSE(rd->on_tracking(frame, tracker.update(frame), at(f)).lost);
    ASSERT_TRUE(rd->presence().armed());
    detector.visible.clear();
    LossVerdict v;
    for (; f < 600 && !v.lost; ++f) v = rd->on_tracking(frame, tracker.update(frame), at(f));
    ASSERT_TRUE(v.lost);
    ASSERT_EQ(v.cause, LossCause::kNoPerson);
  }
  /// Search passes on the unchanged frame; whether one adopted a box.
  bool adopted_within(int passes) {
    for (int i = 0; i < passes; ++i) {
      if (rd->search(frame, i / kFps).has_value()) return true;
    }
    return false;
  }
};

TEST_F(AfterNoPerson, what_the_box_was_lost_on_is_not_adopted_while_the_detector_finds_nobody_there) {
  // The memory answers the figure with NCC ~1 (rules 1-3 hold: the old
  // code re-adopted it within a few passes); the detector does not confirm it.
  EXPECT_FALSE(adopted_within(60));
  EXPECT_EQ(tracker.resumes, 0);
  EXPECT_EQ(rd->last_pass().person_check, 0);
}

TEST_F(AfterNoPerson, a_candidate_the_detector_confirms_is_adopted) {
  // Control: the same candidate, now found by the detector, is adopted
  // (the refusal above is the detector's, not the rules').
  detector.visible = {figure};
  EXPECT_TRUE(adopted_within(60));
  EXPECT_EQ(tracker.resumes, 1);
  EXPECT_EQ(rd->last_pass().person_check, 1);
}

/// The box slides off the person onto background far away while the robot
/// turns: the person is last confirmed with the box centred at x 140; over
/// the next 40 frames the robot turns left by 100 px of scene shift (the
/// person moves to 240 in the image) and the box slides 10 px a frame to
/// centre 540 on background, where it stays until no_person. The checks
/// run one period after the first frame (1/30 s) and every 0.25 s from
/// then: hits at 0.283, 0.533, 0.783 and 1.033 s (frame 31: the box 10 px
/// into its slide, centre 150, still on the person at 142.5, who has moved
/// 2.5 px with the turn); at 1.283 s the box is 60 px off the person. Then
/// 24 misses (rate 1: presence_misses): the loss at 1.033 + 24 x 0.25 =
/// 7.033 s.
class NoPersonAfterSlide : public ::testing::Test {
 protected:
  static constexpr double kTurnPx = 100.0;
  testing::Scene scene{640, 240, 5};
  testing::Figure person{testing::textured_figure(40, 100, 11), {140, 120}};
  testing::NccTracker tracker;
  testing::OracleDetector detector;
  const core::Box background{520, 70, 40, 100};
  std::unique_ptr<Redetector> rd;
  cv::Mat frame;
  double lost_at_s = -1.0;

  void SetUp() override {
    rd = std::make_unique<Redetector>(testing::ncc_params(), detector, tracker);
    frame = scene.render({person});
    ASSERT_TRUE(tracker.init(frame, person.box()));
    rd->start(frame, person.box());
    detector.visible = {person};
    int f = 1;
    for (; f <= 30; ++f) ASSERT_FALSE(rd->on_tracking(frame, tracker.update(frame), at(f), 0.0).lost);
    ASSERT_TRUE(rd->presence().armed());
    const core::Point2 hit_center = person.center;
    LossVerdict v;
    for (; f < 600 && !v.lost; ++f) {
      const double k = std::min(1.0, (f - 30) / 40.0);
      person.center.x_px = hit_center.x_px + k * kTurnPx;
      frame = scene.render({person});
      detector.visible = {person};  // found, but not on the box
      core::Box box = background;
      box.x_px = hit_center.x_px - 20.0 + k * (background.x_px - hit_center.x_px + 20.0);
      v = rd->on_tracking(frame, {box, 0.9, 12.0, false}, at(f), k * kTurnPx);
    }
    ASSERT_TRUE(v.lost);
    ASSERT_EQ(v.cause, LossCause::kNoPerson);
    lost_at_s = at(f - 1);
  }
};

TEST_F(NoPersonAfterSlide, gate_is_centred_where_the_person_was_confirmed_moved_by_the_turn_since) {
  EXPECT_NEAR(lost_at_s, at(211), 1e-9);
  const double h = rd->memory().frozen_box()->h_px;
  const Redetector::Gate gate = rd->search_gate(0.5, 0.0);
  // The last hit's box centre 150 plus the turn since that hit, 100 - 2.5
  // px (the old gate: the background box's centre, 540).
  EXPECT_NEAR(gate.center.x_px, 247.5, 1e-6);
  EXPECT_NEAR(gate.center.y_px, 120.0, 1e-6);
  // Widened by the 6 s between the hit and the loss plus the 0.5 s lost,
  // and by the 97.5 px turn since the hit.
  EXPECT_NEAR(gate.radius_px, rd->gate_radius_px(h, 6.5, 97.5), 1e-6);
  EXPECT_GT(gate.radius_px, rd->gate_radius_px(h, 0.5, 0.0));
}

TEST_F(NoPersonAfterSlide, person_where_it_was_confirmed_is_found_again_at_once) {
  // The old gate around the background box (radius 1.5 heights + half a
  // width at 0.5 s) does not reach the person 300 px away, so nothing was
  // adopted in the first half second.
  std::optional<core::Box> found;
  for (int i = 0; i < 15 && !found; ++i) found = rd->search(frame, i / kFps, 0.0);
  ASSERT_TRUE(found.has_value());
  EXPECT_GE(core::iou(*found, person.box()), 0.7);
}

/// Loads the OTB-layout sequence `name` from the data folder into `seq`;
/// marks the test skipped when the folder is absent (seq stays empty), fails
/// it when the folder does not load.
void load_or_skip(const char* name, std::optional<eval::Sequence>& seq) {
  const std::string dir = std::string(FOLLOWD_DATA_DIR) + "/" + name;
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "needs " << dir;
  std::string error;
  seq = eval::load_sequence(dir, error);
  ASSERT_TRUE(seq) << error;
}

/// First frame on which the check declares absence for `box_of(frame)`, or
/// -1; `armed_at`: the frame it was armed on (-1: never).
template <typename BoxOf>
int absent_frame(const eval::Sequence& seq, BoxOf box_of, int& armed_at) {
  HogPeopleDetector hog(DetectorParams{}, RuleParams{}.max_size_ratio);
  // The budget on the wall clock would make what is checked depend on the
  // machine's load (the budget itself: tests above, on a cost model).
  LossParams p;
  p.presence_budget_ms = 1e3;
  PresenceCheck presence(p, hog);
  armed_at = -1;
  for (std::size_t f = 0; f < seq.frames.size(); ++f) {
    const bool absent = presence.update(seq.frames[f], box_of(f), at(static_cast<int>(f))).absent;
    if (armed_at < 0 && presence.armed()) armed_at = static_cast<int>(f);
    if (absent) return static_cast<int>(f);
  }
  return -1;
}

TEST(PresenceCheckRealFrames, tracked_walkers_are_never_declared_absent) {
  // The OTB/PETS sequences whose target is a whole person (Football1 and
  // Surfer track a head: not what the guider follows). Measured with
  // followd-presence-eval: the longest HOG miss on these is 3.3 s
  // (Basketball), under the 6 s of the defaults.
  for (const char* name : {"Basketball", "Bolt", "Couple", "Crossing", "Woman", "PETS09-S2L1-id15"}) {
    std::optional<eval::Sequence> seq;
    load_or_skip(name, seq);
    if (!seq) return;
    int armed_at = -1;
    EXPECT_EQ(absent_frame(
                  *seq, [&](std::size_t f) { return seq->truth[f]; }, armed_at),
              -1)
        << name;
    EXPECT_GE(armed_at, 0) << name << ": the check never found the walker, so it judged nothing";
  }
}

TEST(PresenceCheckRealFrames, box_slid_beside_the_walker_is_declared_absent_within_the_configured_time) {
  // Woman (20 s): the true box for the first 2 s (frames 0-59), then a box
  // of her size 1.5 widths to her right, on the cars and the street behind
  // her, as a tracker that slid off her would hold. Declared at most 6 s
  // (24 misses x 0.25 s) plus one period after the slide, unless HOG finds
  // a person there: frame 60 + 6.25 x 30 = 247.5, so by frame 248. With
  // slid_off_widths the check at the slide's first frame (60, the one after a
  // hit) finds her where that hit found her, 1.5 widths beside the box:
  // declared at once, not before the slide.
  std::optional<eval::Sequence> seq;
  load_or_skip("Woman", seq);
  if (!seq) return;
  constexpr std::size_t kSlide = 60;
  int armed_at = -1;
  const int f = absent_frame(
      *seq,
      [&](std::size_t i) {
        core::Box b = seq->truth[i];
        if (i >= kSlide) b.x_px += 1.5 * b.w_px;
        return b;
      },
      armed_at);
  ASSERT_GE(armed_at, 0);
  EXPECT_LT(armed_at, static_cast<int>(kSlide));
  EXPECT_GE(f, static_cast<int>(kSlide));
  EXPECT_LE(f, 248);
}

TEST(PresenceCheckRealFrames, tracker_moved_onto_the_street_is_lost_and_the_street_is_never_readopted) {
  // Woman: followd's tracker on her for 2 s (frames 0-59), then restarted
  // on every frame on a box of her size 1.5 widths to her right (the cars
  // and the street), answering strongly, as a filter locked on background
  // does (a free-running one loses this moving street by its response,
  // frame 102: another cause). The presence check calls it (no_person, by
  // frame 248: see above); the memory is then from the frames on her, and
  // no box away from her is adopted for the rest of the sequence (measured
  // without the fix: the street frozen, IoU 0.18 with her, and re-adopted
  // 3 frames after the loss, as in the long walk).
  std::optional<eval::Sequence> seq;
  load_or_skip("Woman", seq);
  if (!seq) return;
  constexpr std::size_t kSlide = 60;
  track::KcfTracker kcf(track::TrackerParams{});
  KcfAppearance appearance(kcf);
  const RedetectParams params;
  HogPeopleDetector hog(params.detector, params.rules.max_size_ratio);
  Redetector rd(params, hog, appearance);
  // What a search pass does must not depend on the machine's load.
  const FixedCostModel cost(hog, appearance);
  rd.set_cost_model(&cost);
  ASSERT_TRUE(kcf.init(seq->frames[0], seq->truth[0]));
  rd.start(seq->frames[0], seq->truth[0]);
  int lost_at = -1;
  for (std::size_t f = 1; f < seq->frames.size(); ++f) {
    const cv::Mat& frame = seq->frames[f];
    const double t = at(static_cast<int>(f));
    if (!rd.lost()) {
      track::TrackResult r = kcf.update(frame);
      if (f >= kSlide) {
        // The street beside her, learnt by the filter on every frame and
        // answering strongly: what a lock on background looks like.
        core::Box street = seq->truth[f];
        street.x_px += 1.5 * street.w_px;
        ASSERT_TRUE(kcf.init(frame, street));
        r = {street, 0.6, 12.0, false};
      }
      const LossVerdict v = rd.on_tracking(frame, r, t);
      if (v.lost && lost_at < 0) {
        ASSERT_EQ(v.cause, LossCause::kNoPerson) << "frame " << f;
        lost_at = static_cast<int>(f);
        ASSERT_TRUE(rd.memory().frozen_box().has_value());
        double best_iou = 0.0;
        for (std::size_t g = 0; g < kSlide; ++g) {
          best_iou = std::max(best_iou, core::iou(*rd.memory().frozen_box(), seq->truth[g]));
        }
        EXPECT_GE(best_iou, 0.5) << "the frozen memory is not from the frames on her";
      }
      continue;
    }
    const auto box = rd.search(frame, t - at(lost_at));
    if (box) {
      EXPECT_GE(core::iou(*box, seq->truth[f]), 0.1) << "adopted something that is not her at frame " << f;
    }
  }
  ASSERT_GT(lost_at, static_cast<int>(kSlide));
  EXPECT_LE(lost_at, 248);
}

TEST(PresenceCheckRealFrames, walker_cut_off_by_the_image_bottom_is_found_in_a_padded_region) {
  // Woman, every 10th frame, the image cut 0.75 of her height below her
  // box's top (the image bottom crosses her thighs, as when the robot is
  // close behind a person), her box the part left in the image. HOG's window
  // (1.25 person heights) around her reaches 0.4 heights below the image:
  // with the region clipped it cannot be placed (measured: 0 of 60 frames),
  // padded (the edge replicated) the detector finds her in 28 of 60.
  std::optional<eval::Sequence> seq;
  load_or_skip("Woman", seq);
  if (!seq) return;
  HogPeopleDetector hog(DetectorParams{}, RuleParams{}.max_size_ratio);
  const auto hits = [&](bool pad) {
    LossParams p;
    p.presence_pad = pad;
    PresenceCheck presence(p, hog);
    std::vector<Detection> found;
    int n = 0;
    int hit = 0;
    for (std::size_t f = 0; f < seq->frames.size(); f += 10) {
      const core::Box truth = seq->truth[f];
      const int bottom = static_cast<int>(truth.y_px + 0.75 * truth.h_px);
      if (truth.y_px < 0.0 || bottom > seq->frames[f].rows) continue;
      const cv::Mat cut = seq->frames[f](cv::Rect(0, 0, seq->frames[f].cols, bottom));
      const core::Box visible{truth.x_px, truth.y_px, truth.w_px, bottom - truth.y_px};
      hog.detect(cut, {presence.region(visible, cut.size()), visible.h_px}, found);
      ++n;
      hit += presence.covers(visible, found) ? 1 : 0;
    }
    return std::pair{hit, n};
  };
  const auto [padded, n] = hits(true);
  const auto [clipped, n_clipped] = hits(false);
  ASSERT_GE(n, 30);
  EXPECT_EQ(clipped, 0);
  EXPECT_GE(padded, n / 3) << padded << " of " << n;
}

}  // namespace
}  // namespace followd::redetect
