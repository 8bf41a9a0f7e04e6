// SPDX-License-Identifier: Apache-2.0
// Scale re-anchor (presence_check.hpp, Redetector::take_rescale): the people
// detector's height resizes the tracked box when several presence hits in a
// row agree on another height than the box's. On scripted detections, on
// followd's tracker through the same glue as the guider (VisionWorker), and
// KcfTracker::rescale itself.
#include <cmath>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "../track/synthetic.hpp"
#include "redetect/kcf_appearance.hpp"
#include "redetect/presence_check.hpp"
#include "redetect/redetector.hpp"
#include "track/kcf_tracker.hpp"

namespace followd::redetect {
namespace {

constexpr double kFps = 30.0;
const cv::Mat kFrame(240, 320, CV_8UC3, cv::Scalar::all(90));
const core::Box kBox{100, 60, 40, 100};

double at(int frame) { return frame / kFps; }

/// HOG's box on `person`: taller by `bias`, the excess above the head, the
/// feet on its bottom (bias 1: the person's own box).
core::Box as_hog_reads(const core::Box& person, double bias = 1.0) {
  return {person.x_px, person.bottom_px() - bias * person.h_px, person.w_px, bias * person.h_px};
}

/// Finds one person, `ratio` x the box's height, centred on the box, as HOG
/// reads it (as_hog_reads): one ratio per call (then the last repeats).
class HeightDetector final : public Detector {
 public:
  std::vector<double> ratios;
  std::size_t calls = 0;
  void detect(const cv::Mat&, const SearchRegion&, std::vector<Detection>& out) override {
    const double r = ratios.at(std::min(calls++, ratios.size() - 1));
    out = {{as_hog_reads(core::Box::from_center(kBox.center(), r * kBox.w_px, r * kBox.h_px)), 1.0}};
  }
};

/// The check taking each hit at its face value (anchor_detection_bias 1): the
/// margins' tests script the readings themselves.
LossParams at_face_value() {
  LossParams p;
  p.anchor_detection_bias = 1.0;
  return p;
}

/// The re-detector's defaults with the check taking hits at face value: the
/// oracle detectors below find the person exactly, without HOG's excess.
RedetectParams oracle_params() {
  RedetectParams p;
  p.loss = at_face_value();
  return p;
}

/// The anchor heights the check reports over its first `checks` checks of kBox (0: none).
std::vector<double> anchors(std::vector<double> ratios, std::size_t checks,
                            const LossParams& params = at_face_value()) {
  HeightDetector detector;
  detector.ratios = std::move(ratios);
  PresenceCheck presence(params, detector);
  std::vector<double> out;
  for (int f = 0; out.size() < checks; ++f) {
    const PresenceVerdict v = presence.update(kFrame, kBox, at(f));
    if (v.checked) out.push_back(v.anchor ? v.anchor->h_px : 0.0);
  }
  return out;
}

TEST(ScaleAnchor, three_hits_agreeing_on_another_height_give_it_once) {
  // Defaults: 3 hits, margin 0.2, agreement 0.1. Ratios 0.70, 0.72, 0.68:
  // each beyond 0.2 of 1 and within 10 % of the run's mean -> on the third,
  // mean 0.70 x 100 px = 70 px; the run then starts again (3 more for the next).
  const auto a = anchors({0.70, 0.72, 0.68, 0.70, 0.70, 0.70}, 6);
  EXPECT_EQ(a[0], 0.0);
  EXPECT_EQ(a[1], 0.0);
  EXPECT_NEAR(a[2], 70.0, 1e-9);
  EXPECT_EQ(a[3], 0.0);
  EXPECT_EQ(a[4], 0.0);
  EXPECT_NEAR(a[5], 70.0, 1e-9);
}

TEST(ScaleAnchor, a_cut_growth_continues_while_hits_find_the_person_taller) {
  // 1.3 x three times: the growth is cut to anchor_max_growth (110 px) and
  // is owed. Hits 1.15x (inside anchor_margin 0.2, beyond
  // anchor_continue_margin 0.1) then continue it: three more -> 110 px
  // again (square: the cut box stayed 0.85x, HOG 1.13-1.18x it for 40 s).
  const std::vector<double> cut_then_taller{1.3, 1.3, 1.3, 1.15, 1.15, 1.15};
  const auto a = anchors(cut_then_taller, 6);
  EXPECT_NEAR(a[2], 110.0, 1e-9);
  EXPECT_EQ(a[3], 0.0);
  EXPECT_EQ(a[4], 0.0);
  EXPECT_NEAR(a[5], 110.0, 1e-9);
  // With the continuation off (its margin = anchor_margin) the 1.15x hits
  // never anchor: the box would stay at the cut size.
  LossParams off = at_face_value();
  off.anchor_continue_margin = off.anchor_margin;
  EXPECT_EQ(anchors(cut_then_taller, 6, off)[5], 0.0);
  // Without a cut growth before, 1.15x is inside the margin: nothing.
  for (const double h : anchors({1.15}, 6)) EXPECT_EQ(h, 0.0);
  // A hit that fits the box (1.05x) ends the owed growth: 1.15x no longer
  // continues it.
  const auto ended = anchors({1.3, 1.3, 1.3, 1.05, 1.15, 1.15, 1.15, 1.15}, 8);
  for (std::size_t i = 3; i < ended.size(); ++i) EXPECT_EQ(ended[i], 0.0) << "check " << i;
  // A shrink owes nothing: 0.7 x 3 then 1.15 x 3 -> only the shrink.
  const auto shrink = anchors({0.7, 0.7, 0.7, 1.15, 1.15, 1.15}, 6);
  EXPECT_NEAR(shrink[2], 70.0, 1e-9);
  for (std::size_t i = 3; i < shrink.size(); ++i) EXPECT_EQ(shrink[i], 0.0) << "check " << i;
}

TEST(ScaleAnchor, a_fitting_or_disagreeing_hit_ends_the_run) {
  // 0.70, 0.90 (within the margin: the box fits, run ends), 0.70, 0.70,
  // 0.50 (off the run's mean 0.70 by 29 %: a new run starts at 0.50),
  // 0.70 (new run), 0.70, 0.70 -> the anchor only on the last.
  const auto a = anchors({0.70, 0.90, 0.70, 0.70, 0.50, 0.70, 0.70, 0.70}, 8);
  for (std::size_t i = 0; i + 1 < a.size(); ++i) EXPECT_EQ(a[i], 0.0) << "check " << i;
  EXPECT_NEAR(a.back(), 70.0, 1e-9);
  // A box too small works the same way: 1.3 x three times -> 130 px (with
  // the growth uncut; a_cut_growth_continues_... has the default cut).
  LossParams uncut = at_face_value();
  uncut.anchor_max_growth = 2.0;
  EXPECT_NEAR(anchors({1.3}, 3, uncut).back(), 130.0, 1e-9);
  // Within the margins nothing ever happens (anchor_shrink_margin 0.1 below
  // the box, anchor_margin 0.2 above it).
  for (const double r : {0.92, 1.15})
    for (const double h : anchors({r}, 10)) EXPECT_EQ(h, 0.0) << "ratio " << r;
}

TEST(ScaleAnchor, a_shorter_person_anchors_beyond_the_shrink_margin) {
  // HOG reads a person too tall, never much too short: 0.85x three times is
  // a box too large (corner seed 5: readings 0.85-0.95 while the box stayed
  // 1.1-1.5x a person walking off). Beyond anchor_shrink_margin 0.1, inside
  // anchor_margin 0.2: the shrink anchors (85 px), uncut.
  const auto a = anchors({0.85, 0.86, 0.84}, 3);
  EXPECT_EQ(a[0], 0.0);
  EXPECT_EQ(a[1], 0.0);
  EXPECT_NEAR(a[2], 85.0, 1e-9);
  // With the shrink margin = anchor_margin (the old rule) nothing happens.
  LossParams off = at_face_value();
  off.anchor_shrink_margin = off.anchor_margin;
  for (const double h : anchors({0.85, 0.86, 0.84}, 6, off)) EXPECT_EQ(h, 0.0);
  // The taller side keeps anchor_margin: 1.15x three times does nothing.
  for (const double h : anchors({1.15}, 6)) EXPECT_EQ(h, 0.0);
  // A shorter hit inside the shrink margin (0.95) ends a shrink run.
  const auto ended = anchors({0.85, 0.85, 0.95, 0.85, 0.85}, 5);
  for (const double h : ended) EXPECT_EQ(h, 0.0);
}

TEST(ScaleAnchor, the_detection_is_read_without_its_excess_above_the_head) {
  // With anchor_detection_bias 1.05 (off by default) HOG's box is read as
  // 1.05 x the person, the excess above the head. quick seed 2: the box
  // 1.16x the figure, HOG 1.09x it, so the raw reading 0.94x the box lay
  // inside anchor_shrink_margin 0.1 and the box stayed 16 % too tall for
  // 20 s. A person 0.895x the box, read 0.94x by HOG: without the bias
  // another height, three hits anchor at 89.5 px.
  constexpr double kBias = 1.05;
  const double person = 0.94 / kBias;
  LossParams biased;
  biased.anchor_detection_bias = kBias;
  /// Finds the person 0.895x the box, centred on it, as HOG does: 0.94x.
  class Hog final : public Detector {
   public:
    std::size_t calls = 0;
    void detect(const cv::Mat&, const SearchRegion&, std::vector<Detection>& out) override {
      ++calls;
      const double r = 0.94 / kBias;
      out = {{as_hog_reads(core::Box::from_center(kBox.center(), r * kBox.w_px, r * kBox.h_px), kBias), 1.0}};
    }
  };
  Hog hog;
  PresenceCheck presence(biased, hog);
  std::optional<core::Box> anchored;
  for (int f = 0; !anchored && f < 300; ++f) anchored = presence.update(kFrame, kBox, at(f)).anchor;
  ASSERT_TRUE(anchored.has_value());
  EXPECT_EQ(hog.calls, 3U);
  EXPECT_NEAR(anchored->h_px, 100.0 * person, 1e-9);
  // On the person (the feet on the detection's bottom), not on the
  // detection's centre 0.05 x 89.5 / 2 = 2.2 px higher.
  const core::Box truth = core::Box::from_center(kBox.center(), person * kBox.w_px, person * kBox.h_px);
  EXPECT_LT(core::center_distance_px(*anchored, truth), 1e-9);
  // Taken at its face value (bias 1) HOG's 0.94x never anchors.
  Hog raw_hog;
  PresenceCheck raw(at_face_value(), raw_hog);
  for (int f = 0; f < 300; ++f)
    EXPECT_FALSE(raw.update(kFrame, kBox, at(f)).anchor.has_value()) << "frame " << f;
  EXPECT_GE(raw_hog.calls, 10U);
}

TEST(ScaleAnchor, a_taller_reading_is_taken_at_its_face_value) {
  // The bias corrects the hits that find the person shorter than the box
  // (the_detection_is_read_without_its_excess_above_the_head); a taller hit
  // is read raw. square seed 1: the box 0.82-0.88x the figure, HOG reading
  // 1.13-1.20x the box (its figure's feet read high, so the excess above
  // the head is not on top of the person's height there); corrected by
  // 1.05 its one growth anchor (12.3 s) never came and the run fell from
  // 92.2 to 76.8 % in band. A detection 1.24x the box three times:
  LossParams biased;
  biased.anchor_detection_bias = 1.05;
  const auto raw = anchors({1.24}, 3, biased);
  EXPECT_NEAR(raw[2], biased.anchor_max_growth * kBox.h_px, 1e-9);  // grown, cut to 1.1x
  // Corrected too (anchor_bias_taller), 1.24 / 1.05 = 1.18 lies inside
  // anchor_margin 0.2: the box would stay.
  LossParams corrected = biased;
  corrected.anchor_bias_taller = true;
  for (const double h : anchors({1.24}, 10, corrected)) EXPECT_EQ(h, 0.0);
}

TEST(ScaleAnchor, kcf_rescale_keeps_the_centre_and_takes_the_new_size) {
  using track::test::draw_person;
  const cv::Mat bg = track::test::texture(cv::Size(320, 240), 11, 2.0);
  const core::Box person = core::Box::from_center({160.0, 120.0}, 40.0, 100.0);
  const cv::Mat frame = draw_person(bg, person);
  track::KcfTracker tracker(track::TrackerParams{});
  ASSERT_TRUE(tracker.init(frame, core::Box::from_center(person.center(), 50.0, 125.0)));
  for (int i = 0; i < 10; ++i) (void)tracker.update(frame);
  const core::Box resized = core::Box::from_center(person.center(), 40.0, 100.0);
  ASSERT_TRUE(tracker.rescale(frame, resized));
  track::TrackResult r;
  for (int i = 0; i < 10; ++i) r = tracker.update(frame);
  // The same still frame, 10 frames on: the box keeps the new size (the
  // scale filter restarted at it; within 3 %) and stays on the person. The
  // model learnt on the 1.25x box sees the person 1.25x larger at first, so
  // its peak drops (0.50, back to 0.63 after 10 frames) and the centre may
  // move a few px (measured 3.1 px): within 5 % of the height.
  EXPECT_NEAR(r.box.h_px, 100.0, 3.0);
  EXPECT_NEAR(r.box.w_px, 40.0, 1.2);
  EXPECT_LT(core::center_distance_px(r.box, person), 5.0);
  EXPECT_FALSE(tracker.rescale(frame, core::Box{}));  // unusable box: refused
}

/// Finds the person wherever the test says it is, as HOG reads it
/// (as_hog_reads; the synthetic figures are not found by HOG; the rule, not
/// the detector, is under test).
class OracleDetector final : public Detector {
 public:
  core::Box person{};
  void detect(const cv::Mat&, const SearchRegion&, std::vector<Detection>& out) override {
    out = {{as_hog_reads(person), 1.0}};
  }
};

/// The person of the tracker's DISABLED acceptance test (feet below the
/// frame at first, shrinking 1.2 % per frame for 80 frames to 0.38, then
/// standing 40 frames) tracked by followd's tracker with the re-detector's
/// loss judgement and presence check, as the guider runs them (the
/// VisionWorker's glue: take_rescale -> KcfTracker::rescale -> rescaled).
/// Returns box / person height at the end.
double final_height_ratio(bool anchor) {
  using track::test::draw_person;
  const cv::Mat bg = track::test::texture(cv::Size(320, 240), 11, 2.0);
  track::KcfTracker tracker(track::TrackerParams{});
  KcfAppearance appearance(tracker);
  OracleDetector detector;
  RedetectParams params = oracle_params();
  if (!anchor) params.loss.anchor_hits = 0;
  Redetector rd(params, detector, appearance);
  core::Box box = core::Box::from_center({160.0, 180.0}, 70.0, 200.0);
  const cv::Mat first = draw_person(bg, box);
  EXPECT_TRUE(tracker.init(first, box));
  rd.start(first, box);
  track::TrackResult r;
  double s = 1.0;
  for (int k = 1; k <= 120; ++k) {
    if (k <= 80) s *= 0.988;
    const double bottom = 280.0 - 80.0 * (1.0 - s) / (1.0 - std::pow(0.988, 80));
    box = core::Box{160.0 - 35.0 * s, bottom - 200.0 * s, 70.0 * s, 200.0 * s};
    detector.person = core::intersection(box, core::Box{0, 0, 320, 240});  // the visible part
    const cv::Mat frame = draw_person(bg, box);
    r = tracker.update(frame);
    EXPECT_FALSE(rd.on_tracking(frame, r, at(k)).lost) << "frame " << k;
    if (const auto resized = rd.take_rescale(); resized && tracker.rescale(frame, *resized)) {
      rd.rescaled(*resized);
      r.box = *resized;
    }
  }
  return r.box.h_px / box.h_px;
}

TEST(ScaleAnchor, box_follows_a_person_shrinking_from_clipped_to_small) {
  // The tracker alone ends at 2.3x the person (its DISABLED test). With the
  // re-anchor the box is resized whenever 3 agreeing hits (0.75 s) find the
  // person more than 20 % off, so at the end it is within about that margin
  // plus what the person shrank during the last run of hits.
  const double with = final_height_ratio(true);
  const double without = final_height_ratio(false);
  EXPECT_NEAR(with, 1.0, 0.25);
  EXPECT_GT(without, 1.5);  // the failure the re-anchor is for, on this tracker
}

/// The first re-anchor the re-detector asks for within 2 s of tracking
/// `box` on a still frame of `person` that the detector finds exactly.
std::optional<core::Box> first_rescale(const core::Box& person, const core::Box& box) {
  using track::test::draw_person;
  const cv::Mat bg = track::test::texture(cv::Size(320, 240), 11, 2.0);
  const cv::Mat frame = draw_person(bg, person);
  track::KcfTracker tracker(track::TrackerParams{});
  KcfAppearance appearance(tracker);
  OracleDetector detector;
  detector.person = person;
  Redetector rd(oracle_params(), detector, appearance);
  EXPECT_TRUE(tracker.init(frame, box));
  rd.start(frame, box);
  for (int k = 1; k <= 60; ++k) {
    const track::TrackResult r = tracker.update(frame);
    EXPECT_FALSE(rd.on_tracking(frame, r, at(k)).lost) << "frame " << k;
    if (auto resized = rd.take_rescale()) return resized;
  }
  return std::nullopt;
}

TEST(ScaleAnchor, resized_box_is_centred_on_the_person_found_not_on_the_old_box) {
  // A box grown 1.45x and downward (its top near the person's, its bottom far
  // below the feet: the human long walk at 144 s), the detector finding the
  // person every check. The re-anchor after 3 hits (0.75 s) asks for a box of
  // the person's height centred on the person (here within 1 px: the oracle
  // finds the person exactly), not on the old box's centre, which is
  // 0.45 x 100 / 2 - 5 = 17.5 px below the person's.
  const core::Box person = core::Box::from_center({160.0, 110.0}, 40.0, 100.0);
  const core::Box grown{160.0 - 29.0, person.y_px - 5.0, 58.0, 145.0};
  const std::optional<core::Box> resized = first_rescale(person, grown);
  ASSERT_TRUE(resized.has_value());
  EXPECT_NEAR(resized->h_px, 100.0, 1.0);
  EXPECT_LT(core::center_distance_px(*resized, person), 1.0);
}

TEST(ScaleAnchor, a_re_anchor_grows_the_box_by_at_most_anchor_max_growth) {
  // The person 1.3x the box: the re-anchor grows the box 1.1x (the default
  // anchor_max_growth), centred on the person, the aspect kept; a larger
  // growth waits for the next run (a box too large holds the background:
  // corner, 10.8 s). A box too large shrinks in one step
  // (resized_box_is_centred_on_the_person_found_not_on_the_old_box).
  const core::Box person = core::Box::from_center({160.0, 120.0}, 52.0, 130.0);
  const auto resized = first_rescale(person, core::Box::from_center(person.center(), 40.0, 100.0));
  ASSERT_TRUE(resized.has_value());
  // 1.1 x the tracked box (within 1 px of the 100 px it started at).
  EXPECT_NEAR(resized->h_px, 110.0, 1.0);
  EXPECT_NEAR(resized->w_px / resized->h_px, 0.4, 1e-3);
  EXPECT_LT(core::center_distance_px(*resized, person), 1.0);
}

/// The box height after 4 s of tracking a 100 px box on a still frame of a
/// person 130 px tall whom the detector finds exactly, the re-anchors applied
/// through the guider's glue (take_rescale -> KcfTracker::rescale -> rescaled).
double height_after_growth(const RedetectParams& params) {
  using track::test::draw_person;
  const cv::Mat bg = track::test::texture(cv::Size(320, 240), 11, 2.0);
  const core::Box person = core::Box::from_center({160.0, 120.0}, 52.0, 130.0);
  const cv::Mat frame = draw_person(bg, person);
  track::KcfTracker tracker(track::TrackerParams{});
  KcfAppearance appearance(tracker);
  OracleDetector detector;
  detector.person = person;
  Redetector rd(params, detector, appearance);
  const core::Box box = core::Box::from_center(person.center(), 40.0, 100.0);
  EXPECT_TRUE(tracker.init(frame, box));
  rd.start(frame, box);
  track::TrackResult r;
  for (int k = 1; k <= 120; ++k) {
    r = tracker.update(frame);
    EXPECT_FALSE(rd.on_tracking(frame, r, at(k)).lost) << "frame " << k;
    if (const auto resized = rd.take_rescale(); resized && tracker.rescale(frame, *resized)) {
      rd.rescaled(*resized);
      r.box = *resized;
    }
  }
  return r.box.h_px;
}

TEST(ScaleAnchor, a_cut_growth_goes_on_to_the_person_in_steps) {
  // 100 px box, 130 px person: the first anchor grows it to 110 px; the
  // person is then 1.18x the box, inside anchor_margin, so without the
  // continuation the box stays there (square). With it the next run grows
  // it to 121 px; then the person is 1.07x, within anchor_continue_margin:
  // done. The tracker's scale filter moves the box a little in between.
  RedetectParams params = oracle_params();
  EXPECT_NEAR(height_after_growth(params), 121.0, 4.0);
  params.loss.anchor_continue_margin = params.loss.anchor_margin;
  EXPECT_NEAR(height_after_growth(params), 110.0, 4.0);
}

}  // namespace
}  // namespace followd::redetect
