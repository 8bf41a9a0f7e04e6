// SPDX-License-Identifier: Apache-2.0
// followd's tracker + re-detector on real frames: PETS09-S2L1 (one walker in
// a crowd) seen through the long-term eval's virtual camera, which pans away
// until the walker is out of view with other people still in view; and
// Crossing, where the tracker holds the target for the whole sequence.
#include <filesystem>

#include <gtest/gtest.h>

#include "long_term.hpp"
#include "redetect/fixed_cost_model.hpp"
#include "redetect/kcf_appearance.hpp"
#include "redetect/redetector.hpp"
#include "sequence.hpp"
#include "track/kcf_tracker.hpp"

namespace followd::redetect {
namespace {

/// followd's tracker and re-detector as followd-eval --long-term builds them.
/// Passes are planned by the fixed cost model, not the wall clock: what the
/// tests see must not depend on the machine's load.
struct TrackerAndRedetector {
  track::KcfTracker kcf{track::TrackerParams{}};
  KcfAppearance appearance{kcf};
  RedetectParams params;
  HogPeopleDetector hog{params.detector, params.rules.max_size_ratio};
  Redetector rd{params, hog, appearance};
  FixedCostModel costs{hog, appearance};
  TrackerAndRedetector() { rd.set_cost_model(&costs); }
};

/// PETS09-S2L1's walker seen through the long-term eval's virtual camera:
/// loads the sequence (skips without the data) and plans the camera's pan as
/// followd-eval --long-term does for a given seed.
class PetsThroughTheVirtualCamera : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string dir = std::string(FOLLOWD_DATA_DIR) + "/PETS09-S2L1-id15";
    if (!std::filesystem::exists(dir)) GTEST_SKIP() << "needs " << dir;
    std::string error;
    seq_ = eval::load_sequence(dir, error);
    ASSERT_TRUE(seq_.has_value()) << error;
    opt_.crop_fraction = 0.5;  // what followd-eval --long-term settles on for this sequence
  }
  /// The camera's pan for `seed`, with at least one out-of-view event.
  void plan(std::uint64_t seed) {
    plan_ = eval::plan_camera(seq_->truth, seq_->frames[0].size(), opt_, seed);
    ASSERT_FALSE(plan_.events.empty());
  }
  [[nodiscard]] int frames() const { return static_cast<int>(seq_->frames.size()); }
  [[nodiscard]] int offset(int i) const { return plan_.offset_px[static_cast<std::size_t>(i)]; }
  /// What the virtual camera sees at frame `i`.
  [[nodiscard]] cv::Mat crop(int i) const {
    return seq_->frames[static_cast<std::size_t>(i)](
        cv::Rect(offset(i), 0, plan_.crop_w, seq_->frames[0].rows));
  }
  /// The walker's true box in the virtual camera's image at frame `i`.
  [[nodiscard]] core::Box truth_at(int i) const {
    const auto& t = seq_->truth[static_cast<std::size_t>(i)];
    return core::Box{t.x_px - offset(i), t.y_px, t.w_px, t.h_px};
  }
  void expect_lost_before_the_box_is_a_width_off(std::uint64_t plan_seed);

  std::optional<eval::Sequence> seq_;
  eval::LongTermOptions opt_;
  eval::CameraPlan plan_;
};

TEST_F(PetsThroughTheVirtualCamera, walker_panned_out_of_view_is_lost_on_the_right_side_and_nobody_adopted) {
  plan(3);
  const auto& ev = plan_.events.front();

  TrackerAndRedetector rig;
  track::KcfTracker& kcf = rig.kcf;
  Redetector& rd = rig.rd;
  ASSERT_TRUE(kcf.init(crop(0), truth_at(0)));
  rd.start(crop(0), truth_at(0));

  int lost_at = -1;
  int frames_lost = 0;
  double ego_px = 0.0;
  for (int i = 1; i < ev.absent_end; ++i) {
    const cv::Mat frame = crop(i);
    if (!rd.lost()) {
      if (rd.on_tracking(frame, kcf.update(frame)).lost && lost_at < 0) lost_at = i;
      continue;
    }
    ego_px -= offset(i) - offset(i - 1);
    ++frames_lost;
    const auto box = rd.search(frame, frames_lost / 30.0, ego_px);
    if (i >= ev.absent_begin) {
      EXPECT_FALSE(box.has_value()) << "adopted something at frame " << i;
    }
  }
  // The camera pans left (or right): the walker leaves on the right (left).
  ASSERT_GE(lost_at, 0) << "never declared lost";
  EXPECT_GE(lost_at, ev.pan_start);
  EXPECT_LE(lost_at, ev.absent_begin + 3);
  EXPECT_TRUE(rd.lost());
  EXPECT_EQ(rd.search_side(), ev.pan_right ? core::Side::kLeft : core::Side::kRight);
}

TEST(RedetectorRealFrames, tracker_holding_the_target_through_a_crossing_is_not_declared_lost) {
  // OTB Crossing: the tracker stays on the walker for all 120 frames (centre
  // within 4 px of the truth on every frame, prec@20 1.000 in followd-eval),
  // while a passer-by crossing next to it halves the PSR for a few frames
  // (frames 49-51: PSR 12-13 against a level of 25, the peak 0.36-0.40
  // against 0.45). That is no loss and must not be declared one.
  const std::string dir = std::string(FOLLOWD_DATA_DIR) + "/Crossing";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "needs " << dir;
  std::string error;
  const auto seq = eval::load_sequence(dir, error);
  ASSERT_TRUE(seq.has_value()) << error;
  TrackerAndRedetector rig;
  track::KcfTracker& kcf = rig.kcf;
  Redetector& rd = rig.rd;
  ASSERT_TRUE(kcf.init(seq->frames[0], seq->truth[0]));
  rd.start(seq->frames[0], seq->truth[0]);
  for (std::size_t i = 1; i < seq->frames.size(); ++i) {
    const auto r = kcf.update(seq->frames[i]);
    // The premise: the tracker is on the target (else the test says nothing).
    ASSERT_LE(core::center_distance_px(r.box, seq->truth[i]), 20.0) << "tracker drifted at frame " << i + 1;
    const auto v = rd.on_tracking(seq->frames[i], r);
    ASSERT_FALSE(v.lost) << "declared lost at frame " << i + 1 << " (" << to_string(v.cause) << "), peak "
                         << r.peak << " psr " << r.psr;
  }
}

/// PETS09-S2L1 through the long-term eval's virtual camera with the events of
/// `plan_seed`, run as followd-eval's variant without ego-motion runs it: the
/// walker is re-acquired on weak evidence (the colour tier or rule 2 by the
/// clothes: the filter is retrained on the box, which sits 9-12 px to her
/// right, on a sign), stands still beside the sign for 40 frames, then walks
/// off while a passer-by crosses behind; the box stays on the sign (still in
/// the scene while the camera pans after her). Expects the loss declared
/// before the box is a box width away from her.
void PetsThroughTheVirtualCamera::expect_lost_before_the_box_is_a_width_off(std::uint64_t plan_seed) {
  plan(plan_seed);

  TrackerAndRedetector rig;
  track::KcfTracker& kcf = rig.kcf;
  Redetector& rd = rig.rd;
  ASSERT_TRUE(kcf.init(crop(0), truth_at(0)));
  rd.start(crop(0), truth_at(0));

  int resumed_at = -1;  // the first re-acquisition
  core::Box resumed_box{};
  bool weak_resume = false;
  int lost_again_at = -1;
  int off_target_at = -1;  // the first tracked frame the box is a width away from her
  int frames_lost = 0;
  for (int i = 1; i < frames() && lost_again_at < 0; ++i) {
    const cv::Mat frame = crop(i);
    if (!rd.lost()) {
      const auto r = kcf.update(frame);
      const auto v = rd.on_tracking(frame, r, i / opt_.fps);
      if (resumed_at < 0) {
        if (v.lost) frames_lost = 0;
        continue;
      }
      if (v.lost) {
        lost_again_at = i;
      } else if (off_target_at < 0 && core::center_distance_px(r.box, truth_at(i)) > r.box.w_px) {
        off_target_at = i;
      }
      continue;
    }
    ++frames_lost;
    const auto box = rd.search(frame, frames_lost / opt_.fps);
    if (box && resumed_at < 0) {
      resumed_at = i;
      resumed_box = *box;
      weak_resume = rd.last_pass().colour_tier || rd.last_pass().by_clothes;
    }
  }
  // The premise: the weak resume on her, before the walk-off.
  ASSERT_GE(resumed_at, plan_.events.front().absent_end) << "never re-acquired";
  ASSERT_TRUE(weak_resume) << "re-acquired at frame " << resumed_at + 1 << " on strict evidence";
  ASSERT_LE(core::center_distance_px(resumed_box, truth_at(resumed_at)), 20.0);
  ASSERT_GE(lost_again_at, 0) << "never declared lost after the resume at frame " << resumed_at + 1
                              << "; the box a width off her from frame " << off_target_at + 1;
  EXPECT_LT(off_target_at, 0) << "the box was a width off her from frame " << off_target_at + 1
                              << ", declared lost only at frame " << lost_again_at + 1;
}

TEST_F(PetsThroughTheVirtualCamera,
       box_left_on_the_background_after_a_weak_resume_is_lost_before_the_target_is_a_width_off) {
  // Seed 2: the peak falls to 0.39, under 0.6 x the retrained filter's own
  // peak level (0.66), not under 0.6 x the level carried over from before
  // the loss (0.61).
  // The seed followd-eval --long-term --seed 2 prints for this sequence.
  expect_lost_before_the_box_is_a_width_off(5416415029411696841ULL);
}

TEST_F(PetsThroughTheVirtualCamera,
       box_she_walked_out_from_under_is_lost_when_the_detector_finds_her_beside_it) {
  // Seed 1: the peak falls to 0.39-0.41, just above 0.6 x the level (0.39):
  // one weak frame. The presence check's hit at frame 150 finds her 0.2
  // widths from the box; the next check (frame 158) finds her at the same
  // place, 0.8 widths beside the box (PresenceCheck's slid_off_widths).
  // The seed followd-eval --long-term --seed 1 prints for this sequence.
  expect_lost_before_the_box_is_a_width_off(16821914438049551606ULL);
}

}  // namespace
}  // namespace followd::redetect
