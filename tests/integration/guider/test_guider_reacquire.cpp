// SPDX-License-Identifier: Apache-2.0
// The whole guider on synthetic scenes, in closed loop: the target walks out
// of view on the left faster than the robot can turn, the guider goes LOST,
// then SEARCH turning left (the real servo::Controller on a simulated
// drive, whose rotation pans the camera), and either finds the same person
// again when the turn brings it back into view, or, when a different person
// is there instead, never adopts them and stops after the search time-out.
//
// The re-detector is the real one (rules 1-3, memory, re-location) behind the
// daemon's adapter (app::RedetectorPorts), fed with the ego-motion the guider
// integrates from the drive; the tracker/appearance is the NCC stand-in and
// the detector the oracle of the re-detector's own scenario tests
// (tests/unit/redetect/fakes.hpp), so what is under test is the wiring and
// the state machine, not the correlation filter or HOG.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "app/guider_parts.hpp"
#include "closed_loop_world.hpp"
#include "fakes.hpp"

namespace followd::guider {
namespace {

using redetect::testing::Figure;
using redetect::testing::NccTracker;
using redetect::testing::OracleDetector;
using redetect::testing::Scene;
using redetect::testing::textured_figure;

constexpr double kPanoWidth = 3000.0;
constexpr double kPanoCenter = 1500.0;  // optical axis at heading 0
constexpr double kWalkSpeed = 600.0;    // px/s in the panorama, > 1.5 rad/s * 277 px/rad
constexpr double kWalkTime = 1.2;       // s, then the target stands
// Where it stands: 1500 - 600 * 1.2 = 780, about 2.6 rad (150 deg) of turn to
// the left of where it started; the robot follows part of the way.
constexpr double kStandX = kPanoCenter - kWalkSpeed * kWalkTime;

struct LoopRun {
  std::vector<Transition> transitions;
  double lost_at_s = -1.0;
  double refollow_at_s = -1.0;
  double stopped_at_s = -1.0;
  double search_w_min = 1e9, search_w_max = -1e9;  ///< servo yaw command during SEARCH
  int frames_after_refollow = 0;
  int frames_on_target_after_refollow = 0;  ///< measured box IoU >= 0.5 with the truth
  int passes_with_stranger_in_view = 0;     ///< stranger fully in view and among the candidates
  double stranger_best_peak = 0.0;
};

class GuiderReacquire : public ::testing::Test {
 protected:
  app::Config cfg = testing::small_camera_config();
  Scene scene{static_cast<int>(kPanoWidth), 240, 5};
  Figure target{textured_figure(40, 100, 11), {kPanoCenter, 120}};
  Figure stranger{textured_figure(40, 100, 22), {kStandX, 120}};
  NccTracker tracker;
  OracleDetector detector;

  GuiderReacquire() {
    cfg.guider.search_timeout_s = 6.0;
    // NCC's response scale (as in tests/unit/redetect/test_redetector.cpp):
    // near 1 on the memorised texture, rarely above 0.4 on another.
    cfg.redetect.loss.min_peak = 0.5;
    cfg.redetect.loss.confident_peak = 0.8;
    cfg.redetect.loss.min_psr = 3.0;
    cfg.redetect.loss.confident_psr = 4.0;
    cfg.redetect.rules.accept_threshold = 0.6;
    // A budget no pass reaches (as in test_redetector.cpp): the search is
    // budget-adaptive, and on a loaded machine the detector's measured cost
    // left it out of most passes (1 pass with the stranger as a candidate
    // instead of ~60), so what is probed must not depend on the load here.
    cfg.redetect.detector.budget_ms = 1000.0;
  }

  LoopRun run(bool target_returns, double seconds) {
    redetect::Redetector rd(cfg.redetect, detector, tracker);
    app::RedetectorPorts ports(rd, cfg.redetect.rules);
    bool target_visible = true;
    const auto place = [&](double t) {
      target.center.x_px = kPanoCenter - kWalkSpeed * std::min(t, kWalkTime);
      // Not returning: the target leaves through a door once out of view,
      // and a different person stands where it went.
      target_visible = target_returns || t < kWalkTime;
    };
    const auto in_image = [](const Figure& f, double x0) {
      Figure g = f;
      g.center.x_px -= x0;
      return g;
    };
    std::vector<Figure> shown;
    int view_left = 0;  // panorama column of the image's left edge, as rendered
    testing::ClosedLoop loop(cfg, {tracker, nullptr, &ports, &ports}, kPanoCenter,
                             [&](core::Timestamp, double x0) {
                               std::vector<Figure> world;
                               if (target_visible) world.push_back(target);
                               if (!target_returns) world.push_back(stranger);
                               const cv::Mat pano = scene.render(world);
                               view_left = std::clamp(static_cast<int>(std::lround(x0)), 0, pano.cols - 320);
                               shown.clear();
                               for (const auto& f : world) shown.push_back(in_image(f, view_left));
                               detector.visible = shown;  // the oracle sees exactly what is drawn
                               return pano(cv::Rect(view_left, 0, 320, 240)).clone();
                             });
    EXPECT_TRUE(loop.bring_up());
    place(0.0);
    const core::Box first = core::Box::from_center({160.0, 120.0}, 40, 100);
    EXPECT_EQ(loop.start(first), nullptr);

    LoopRun r;
    while (loop.t_s() < seconds) {
      place(loop.t_s());
      const app::StepResult s = loop.step();
      const State state = s.vision.state;
      if (state == State::kSearch) {
        r.search_w_min = std::min(r.search_w_min, s.servo.twist.angular_rad_s);
        r.search_w_max = std::max(r.search_w_max, s.servo.twist.angular_rad_s);
      }
      if (!s.frame) continue;
      if ((state == State::kLost || state == State::kSearch) && r.lost_at_s < 0) r.lost_at_s = loop.t_s();
      if (state == State::kFollow && r.lost_at_s >= 0 && r.refollow_at_s < 0) r.refollow_at_s = loop.t_s();
      if (state == State::kStopped && r.stopped_at_s < 0) r.stopped_at_s = loop.t_s();
      if (r.refollow_at_s >= 0 && state == State::kFollow) {
        ++r.frames_after_refollow;
        const core::Box truth = in_image(target, view_left).box();
        if (core::iou(s.vision.measurement.box, truth) >= 0.5) ++r.frames_on_target_after_refollow;
      }
      if (!target_returns && state == State::kSearch) {
        const core::Box b = shown.back().box();  // the stranger, image coordinates
        if (b.x_px >= 0 && b.right_px() <= 320 && rd.last_pass().candidates >= 2) {
          ++r.passes_with_stranger_in_view;
          r.stranger_best_peak = std::max(r.stranger_best_peak, rd.last_pass().best_peak);
        }
      }
    }
    r.transitions = loop.transitions();
    return r;
  }
};

std::string trace(const std::vector<Transition>& ts) {
  std::string s;
  for (const auto& t : ts)
    s += std::string(to_string(t.from)) + "->" + std::string(to_string(t.to)) + " (" + t.reason + ")\n";
  return s;
}

TEST_F(GuiderReacquire, target_out_of_view_is_searched_to_the_left_and_followed_again_when_back) {
  const LoopRun r = run(/*target_returns=*/true, 8.0);
  const std::string log = trace(r.transitions);
  ASSERT_GE(r.lost_at_s, 0.0) << log;
  // Lost while it was still walking away (it walks 1.2 s; leaving a 320 px
  // view at a relative speed of at least 600 - 415 px/s takes < 1 s).
  EXPECT_LT(r.lost_at_s, kWalkTime + 0.2) << log;
  ASSERT_GE(r.transitions.size(), 4u) << log;
  EXPECT_EQ(r.transitions[1].from, State::kFollow) << log;
  EXPECT_EQ(r.transitions[1].to, State::kLost) << log;
  EXPECT_EQ(r.transitions[2].to, State::kSearch) << log;
  EXPECT_EQ(std::string(r.transitions[2].reason), "active search: turning left") << log;
  // The servo turned left (CCW, w > 0) while searching, up to the search
  // rate (0.5 rad/s), never right.
  EXPECT_GE(r.search_w_min, 0.0);
  EXPECT_NEAR(r.search_w_max, cfg.servo.search_rate_rad_s, 0.05);
  // The turn brings it back into view and it is re-detected and followed.
  ASSERT_GE(r.refollow_at_s, 0.0) << log;
  EXPECT_EQ(r.transitions[3].to, State::kFollow) << log;
  EXPECT_EQ(std::string(r.transitions[3].reason), "re-detected: candidate passed rules 1-3") << log;
  // Followed to the end on the target itself: every frame after the re-detection.
  EXPECT_GT(r.frames_after_refollow, 30) << log;
  EXPECT_EQ(r.frames_on_target_after_refollow, r.frames_after_refollow) << log;
  EXPECT_EQ(r.transitions.size(), 4u) << log;  // nothing after: no second loss, no stop
}

TEST_F(GuiderReacquire, a_different_person_where_the_target_went_is_never_adopted_and_the_robot_stops) {
  const LoopRun r = run(/*target_returns=*/false, 9.0);
  const std::string log = trace(r.transitions);
  ASSERT_GE(r.lost_at_s, 0.0) << log;
  EXPECT_LT(r.refollow_at_s, 0.0) << "adopted the stranger\n" << log;
  // The turn brought the stranger into view and it was probed, not overlooked:
  // the stranger is fully in view for (320 - 40) px / (0.5 rad/s * 277 px/rad)
  // = 2 s of the search, about 60 frames.
  EXPECT_GT(r.passes_with_stranger_in_view, 30);
  EXPECT_LT(r.stranger_best_peak, cfg.redetect.rules.accept_threshold);
  EXPECT_GE(r.search_w_min, 0.0);
  EXPECT_NEAR(r.search_w_max, cfg.servo.search_rate_rad_s, 0.05);
  // STOPPED on the first frame after search_timeout_s (6 s) from the loss.
  ASSERT_GE(r.stopped_at_s, 0.0) << log;
  EXPECT_NEAR(r.stopped_at_s - r.lost_at_s, cfg.guider.search_timeout_s, 1.0 / 30.0 + 0.011) << log;
  ASSERT_EQ(r.transitions.size(), 4u) << log;
  EXPECT_EQ(r.transitions[3].to, State::kStopped) << log;
  EXPECT_EQ(std::string(r.transitions[3].reason), "search timeout: target not re-detected") << log;
}

TEST(RedetectorPorts, a_person_in_the_targets_clothes_is_the_candidate_to_keep_in_view_not_the_target) {
  // Lost; back in view: someone in the target's clothes but another shading
  // (the memory answers it weakly: not a pending candidate) and someone in
  // other clothes. On the passes that ran the people detector, the one in
  // the target's clothes is the candidate the servo keeps in view; nobody
  // is adopted.
  const cv::Vec3b shirt{40, 40, 200}, trousers{90, 40, 40};
  redetect::testing::Scene scene{320, 240, 3};
  Figure target{redetect::testing::dressed_figure(40, 100, 11, shirt, trousers), {160, 120}};
  NccTracker tracker;
  OracleDetector detector;
  const redetect::RedetectParams params = redetect::testing::ncc_params();
  redetect::Redetector rd(params, detector, tracker);
  app::RedetectorPorts ports(rd, params.rules);
  const cv::Mat first = scene.render({target});
  ASSERT_TRUE(tracker.init(first, target.box()));
  ports.start(first, target.box());
  for (int i = 1; i < 100 && !rd.lost(); ++i) {
    target.center.x_px -= 5.0;
    const cv::Mat frame = scene.render({target});
    (void)rd.on_tracking(frame, tracker.update(frame));
  }
  ASSERT_TRUE(rd.lost());
  const Figure same_clothes{redetect::testing::dressed_figure(40, 100, 99, shirt, trousers), {40, 120}};
  const Figure other_clothes{redetect::testing::dressed_figure(40, 100, 7, {200, 200, 40}, {40, 200, 40}),
                             {110, 120}};
  detector.visible = {same_clothes, other_clothes};
  const cv::Mat frame = scene.render({same_clothes, other_clothes});
  int detector_passes = 0;
  for (int i = 0; i < 10; ++i) {
    ASSERT_FALSE(ports.search(frame, 0.1 + i / 30.0, 0.0, 0.0).has_value()) << i;
    ASSERT_FALSE(rd.pending_center().has_value()) << i;  // the memory does not vouch for it
    if (rd.last_pass().detections < 1) continue;
    ++detector_passes;
    const std::optional<core::Point2> c = ports.pending_candidate();
    ASSERT_TRUE(c.has_value()) << i;
    EXPECT_NEAR(c->x_px, 40.0, 1.0);
  }
  EXPECT_GT(detector_passes, 0);
  EXPECT_TRUE(rd.lost());
}

TEST(RedetectorPorts, after_a_no_person_loss_the_search_aims_where_the_persons_walk_leads) {
  // The target walks left at 30 px/s on a 640 px view (x = 560 - 30 t);
  // the people detector finds it for the first second (the presence hits),
  // then no longer, until the presence check declares no_person (6.8 s).
  // The search's aim is the walk's gate centre: the last hit's place moved
  // by the walk at the hits for the 6 s since, and by the robot's rotation:
  // where the person, walking on, really is (within 0.1 heights).
  redetect::testing::Scene scene{640, 240, 3};
  Figure target{redetect::testing::dressed_figure(40, 100, 11, {30, 30, 200}, {200, 60, 30}), {560, 120}};
  const redetect::RedetectParams params = redetect::testing::ncc_params();
  redetect::testing::Rig rig{params};
  app::RedetectorPorts ports(rig.rd, params.rules);
  ASSERT_TRUE(rig.tracker.init(scene.render({target}), target.box()));
  ports.start(scene.render({target}), target.box());
  redetect::LossVerdict v;
  double lost_at_s = 0.0;
  for (int f = 1; f < 600 && !v.lost; ++f) {
    target.center.x_px -= 1.0;
    rig.detector.visible.clear();
    if (f <= 30) rig.detector.visible.push_back(target);
    lost_at_s = f / 30.0;
    v = rig.track(scene.render({target}), lost_at_s);
  }
  ASSERT_TRUE(v.lost);
  ASSERT_EQ(v.cause, redetect::LossCause::kNoPerson);
  const cv::Mat empty = scene.render({});
  ASSERT_FALSE(ports.search(empty, 0.1, 0.0, 0.0).has_value());
  std::optional<core::Point2> aim = ports.search_aim();
  ASSERT_TRUE(aim.has_value());
  EXPECT_NEAR(aim->x_px, 560.0 - 30.0 * (lost_at_s + 0.1), 10.0);
  // 2 s later, the robot having turned left (the scene 50 px right).
  ASSERT_FALSE(ports.search(empty, 2.1, 50.0, 0.0).has_value());
  aim = ports.search_aim();
  ASSERT_TRUE(aim.has_value());
  EXPECT_NEAR(aim->x_px, 560.0 - 30.0 * (lost_at_s + 2.1) + 50.0, 10.0);
  EXPECT_NEAR(aim->x_px, rig.rd.walk_gate(2.1, 50.0)->center.x_px, 1e-9);
}

TEST(RedetectorPorts, after_a_loss_of_another_cause_the_search_has_no_aim) {
  // Lost by the response (the target walked out of view): no presence hits
  // to predict a walk from; the search sweeps toward its side.
  redetect::testing::Scene scene{320, 240, 3};
  Figure target{textured_figure(40, 100, 11), {160, 120}};
  const redetect::RedetectParams params = redetect::testing::ncc_params();
  redetect::testing::Rig rig{params};
  app::RedetectorPorts ports(rig.rd, params.rules);
  ASSERT_TRUE(rig.tracker.init(scene.render({target}), target.box()));
  ports.start(scene.render({target}), target.box());
  for (int i = 1; i < 100 && !rig.rd.lost(); ++i) {
    target.center.x_px -= 5.0;
    (void)rig.track(scene.render({target}));
  }
  ASSERT_TRUE(rig.rd.lost());
  ASSERT_FALSE(ports.search(scene.render({}), 0.1, 0.0, 0.0).has_value());
  EXPECT_FALSE(ports.search_aim().has_value());
}

}  // namespace
}  // namespace followd::guider
