// SPDX-License-Identifier: Apache-2.0
// The daemon's guider parts as `followd run` builds them (followd's KCF+TCB
// tracker, HOG, redetect::Redetector over the tracker's filter, through
// app::make_guider_parts) on real frames: PETS09-S2L1, one walker in a crowd,
// seen through the long-term eval's virtual camera (a crop that follows the
// walker, then pans away until it is out of view). The pan is fed to the
// guider as the robot's heading, so the re-detector gets it as ego-motion.
// Open loop: the camera's motion is scripted, not commanded by the servo.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <string>

#include "app/guider_parts.hpp"
#include "long_term.hpp"
#include "sequence.hpp"

namespace followd::guider {
namespace {

struct RealRun {
  int lost_at = -1, search_at = -1, stopped_at = -1;
  int follow_while_absent = 0;  ///< frames in FOLLOW while the walker is out of view
  int refollow_at = -1;         ///< first FOLLOW frame after the loss
  int follow_off_target = 0;    ///< FOLLOW frames after the loss with IoU < 0.3 to the walker
  core::Side side = core::Side::kUnknown;
  std::vector<Transition> log;
};

class GuiderRealFrames : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string dir = std::string(FOLLOWD_DATA_DIR) + "/PETS09-S2L1-id15";
    if (!std::filesystem::exists(dir)) GTEST_SKIP() << "needs " << dir;
    std::string error;
    auto s = eval::load_sequence(dir, error);
    ASSERT_TRUE(s.has_value()) << error;
    seq = std::move(*s);
    eval::LongTermOptions opt;
    opt.crop_fraction = 0.5;  // as tests/unit/redetect/test_redetector_real.cpp
    plan = eval::plan_camera(seq.truth, seq.frames[0].size(), opt, 3);
    ASSERT_FALSE(plan.events.empty());
  }

  /// Frames 0.. of the virtual camera; from `freeze_at` on the camera stays
  /// where it is (the walker never comes back into view) while the crowd
  /// keeps walking.
  RealRun run(int freeze_at) {
    app::GuiderParts parts = app::make_guider_parts(cfg);
    // As the simulator: the re-detection and presence budgets by the fixed
    // cost model, so the run does not depend on the machine's load (under
    // load the wall-clock budget had cut the presence checks and the loss
    // came 67 frames late).
    parts.redetection->use_fixed_cost_budget();
    VisionWorker vision(cfg.guider, cfg.camera, parts.vision());
    const double fx = cfg.camera.fx_px * plan.crop_w / cfg.camera.width_px;
    const auto offset = [&](int i) {
      return plan.offset_px[static_cast<std::size_t>(std::min(i, freeze_at))];
    };
    const auto& ev = plan.events.front();
    RealRun r;
    for (int i = 0; i < static_cast<int>(seq.frames.size()); ++i) {
      hal::Frame f;
      f.image =
          seq.frames[static_cast<std::size_t>(i)](cv::Rect(offset(i), 0, plan.crop_w, seq.frames[0].rows));
      f.stamp = core::Timestamp{} + core::from_seconds(i / 30.0);
      f.seq = static_cast<std::uint64_t>(i);
      // The camera moving right by d px is the robot turning right (CW) by d / fx.
      ServoReport servo;
      servo.heading_rad = -offset(i) / fx;
      if (i == 0) {
        const core::Box& t = seq.truth[0];
        EXPECT_EQ(vision.command({CommandKind::kStart, true, {t.x_px - offset(0), t.y_px, t.w_px, t.h_px}}),
                  nullptr);
      }
      const VisionOutput out = vision.process(f, servo, f.stamp);
      if (out.state == State::kLost && r.lost_at < 0) {
        r.lost_at = i;
        r.side = out.measurement.search_side;
      }
      if (out.state == State::kSearch && r.search_at < 0) r.search_at = i;
      if (out.state == State::kStopped && r.stopped_at < 0) r.stopped_at = i;
      if (i >= ev.absent_begin && i >= freeze_at && out.state == State::kFollow) ++r.follow_while_absent;
      if (r.lost_at >= 0 && out.state == State::kFollow) {
        if (r.refollow_at < 0) r.refollow_at = i;
        const core::Box& t = seq.truth[static_cast<std::size_t>(i)];
        if (core::iou(out.measurement.box, {t.x_px - offset(i), t.y_px, t.w_px, t.h_px}) < 0.3)
          ++r.follow_off_target;
      }
      Transition t;
      while (vision.pop_transition(t)) r.log.push_back(t);
    }
    return r;
  }

  app::Config cfg;
  eval::Sequence seq;
  eval::CameraPlan plan;
};

std::string trace(const std::vector<Transition>& ts) {
  std::string s;
  for (const auto& t : ts)
    s += "frame " + std::to_string(t.frame_seq) + ": " + std::string(to_string(t.from)) + "->" +
         std::string(to_string(t.to)) + " (" + t.reason + ")\n";
  return s;
}

TEST_F(GuiderRealFrames, walker_panned_out_of_view_is_searched_on_its_side_nobody_adopted_then_stopped) {
  const auto& ev = plan.events.front();
  // The camera stops once the walker is fully out of view and stays there.
  const int freeze_at = ev.absent_begin;
  const int frames_left = static_cast<int>(seq.frames.size()) - freeze_at;
  // Time out well inside what is left of the clip: half of it.
  cfg.guider.search_timeout_s = 0.5 * frames_left / 30.0;
  const RealRun r = run(freeze_at);
  const std::string log = trace(r.log);
  ASSERT_GE(r.lost_at, 0) << log;
  EXPECT_GE(r.lost_at, ev.pan_start) << log;
  EXPECT_LE(r.lost_at, ev.absent_begin + 3) << log;
  // The camera pans right (left): the walker leaves on the left (right).
  EXPECT_EQ(r.side, ev.pan_right ? core::Side::kLeft : core::Side::kRight) << log;
  EXPECT_GT(r.search_at, r.lost_at) << log;
  // The crowd keeps walking through the view: nobody is taken for the walker.
  EXPECT_EQ(r.follow_while_absent, 0) << log;
  ASSERT_GE(r.stopped_at, 0) << log;
  // STOPPED on the first frame more than search_timeout_s after the loss.
  EXPECT_NEAR((r.stopped_at - r.lost_at) / 30.0, cfg.guider.search_timeout_s, 1.0 / 30.0 + 1e-9) << log;
}

TEST_F(GuiderRealFrames, walker_panned_back_into_view_is_only_ever_followed_on_itself) {
  const auto& ev = plan.events.front();
  const RealRun r = run(static_cast<int>(seq.frames.size()));  // the plan pans back
  const std::string log = trace(r.log);
  ASSERT_GE(r.lost_at, 0) << log;
  ASSERT_GE(ev.back_in_view, 0) << "the plan must bring the walker back for this test";
  // Whatever the guider follows after the loss is the walker, never another
  // pedestrian. Whether it is re-detected at all is the re-detector's
  // recovery rate (issue 4, measured by followd-eval --long-term), recorded
  // here, not asserted.
  EXPECT_EQ(r.follow_off_target, 0) << log;
  RecordProperty("refollow_frame", r.refollow_at);
  RecordProperty("back_in_view_frame", ev.back_in_view);
  std::cout << "[ info ] walker back in view at frame " << ev.back_in_view << ", re-detected at frame "
            << r.refollow_at << " (-1: not)\n"
            << log;
}

}  // namespace
}  // namespace followd::guider
