// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <deque>
#include <optional>
#include <string>

#include "fakes.hpp"

namespace followd::guider {
namespace {

using testing::FakeDetector;
using testing::FakeReacquirer;
using testing::FakeTracker;
using testing::frame_at;

constexpr double kDt = 1.0 / 30.0;  // frame period of the scripted runs

struct Rig {
  GuiderParams params;
  core::CameraParams camera = [] {  // 640x480, fx 554 (not the default: the figures below use it), cx 319.5
    core::CameraParams c;
    c.fx_px = c.fy_px = 554.0;
    return c;
  }();
  FakeTracker tracker;
  FakeDetector detector;
  FakeReacquirer reacquirer;
  std::uint64_t seq = 0;
  double t = 0.0;

  VisionWorker make(bool with_detector = true, bool with_reacquirer = true) {
    return VisionWorker(params, camera,
                        VisionParts{tracker, with_detector ? &detector : nullptr, nullptr,
                                    with_reacquirer ? &reacquirer : nullptr});
  }
  /// A worker whose losses `judge` decides (no detector, no reacquirer).
  VisionWorker make_judged(guider::testing::FakeLossJudge& judge) {
    return VisionWorker(params, camera, VisionParts{tracker, nullptr, &judge, nullptr});
  }
  VisionOutput next(VisionWorker& w, ServoReport r = {}) {
    t += kDt;
    return w.process(frame_at(t, ++seq), r, core::from_ns(0));
  }
  /// Commands following `box` and plays the frame that starts it.
  void start(VisionWorker& w, const core::Box& box) {
    EXPECT_EQ(w.command({CommandKind::kStart, true, box}), nullptr);
    next(w);
  }
  /// Starts following `start`, then plays `script` (a tracker result a
  /// frame); returns the output of its last frame.
  VisionOutput start_then_play(VisionWorker& w, const core::Box& start,
                               std::deque<track::TrackResult> script) {
    this->start(w, start);
    const std::size_t frames = script.size();
    tracker.script = std::move(script);
    VisionOutput out;
    for (std::size_t i = 0; i < frames; ++i) out = next(w);
    return out;
  }
};

std::vector<Transition> drain(VisionWorker& w) {
  std::vector<Transition> out;
  Transition t;
  while (w.pop_transition(t)) out.push_back(t);
  return out;
}

TEST(VisionWorker, start_with_a_box_follows_from_the_next_frame) {
  Rig rig;
  VisionWorker w = rig.make();
  EXPECT_EQ(rig.next(w).state, State::kIdle);
  const core::Box box{300, 200, 40, 120};
  EXPECT_EQ(w.command({CommandKind::kStart, true, box}), nullptr);
  const VisionOutput out = rig.next(w);
  EXPECT_EQ(out.state, State::kFollow);
  EXPECT_EQ(out.measurement.state, core::TargetState::kTracking);
  EXPECT_EQ(out.measurement.box, box);
  EXPECT_EQ(out.measurement.frame_seq, rig.seq);
  ASSERT_EQ(rig.tracker.inits.size(), 1u);
  EXPECT_EQ(rig.tracker.inits[0], box);
  const auto log = drain(w);
  ASSERT_EQ(log.size(), 1u);
  EXPECT_EQ(log[0].from, State::kIdle);
  EXPECT_EQ(log[0].to, State::kFollow);
  EXPECT_EQ(std::string(log[0].reason), "start command with a box");
}

TEST(VisionWorker, never_picks_a_target_without_a_start_command) {
  Rig rig;
  rig.detector.people = {{300, 180, 40, 120}};  // a person dead ahead
  VisionWorker w = rig.make();
  for (int i = 0; i < 50; ++i) EXPECT_EQ(rig.next(w).state, State::kIdle);
  EXPECT_EQ(rig.detector.calls, 0);
  EXPECT_TRUE(rig.tracker.inits.empty());
}

TEST(VisionWorker, bad_requests_are_refused_and_change_nothing) {
  Rig rig;
  VisionWorker w = rig.make(/*with_detector=*/false);
  EXPECT_NE(w.command({CommandKind::kStart, true, {10, 10, -5, 20}}), nullptr);  // negative width
  EXPECT_NE(w.command({CommandKind::kStart, false, {}}), nullptr);       // no detector to acquire with
  EXPECT_NE(w.command({CommandKind::kClearEstop, false, {}}), nullptr);  // nothing latched
  EXPECT_EQ(rig.next(w).state, State::kIdle);
  EXPECT_TRUE(drain(w).empty());
}

TEST(VisionWorker, acquisition_takes_the_person_nearest_the_centre_after_n_frames) {
  Rig rig;
  rig.params.acquire_confirm_frames = 3;
  // Centre (319.5, 240). Person A centre (340, 240): 20.5 px off; person B
  // centre (200, 240): 119.5 px off, still inside the 20 deg cone
  // (tan 20 deg * 554 = 201.6 px). A must win.
  const core::Box a{320, 180, 40, 120};
  const core::Box b{180, 180, 40, 120};
  rig.detector.people = {b, a};
  VisionWorker w = rig.make();
  EXPECT_EQ(w.command({CommandKind::kStart, false, {}}), nullptr);
  EXPECT_EQ(rig.next(w).state, State::kAcquire);  // command applied
  EXPECT_EQ(rig.next(w).state, State::kAcquire);  // seen 1
  EXPECT_EQ(rig.next(w).state, State::kAcquire);  // seen 2
  EXPECT_EQ(rig.next(w).state, State::kFollow);   // seen 3 = confirm_frames
  ASSERT_EQ(rig.tracker.inits.size(), 1u);
  EXPECT_EQ(rig.tracker.inits[0], a);
}

TEST(VisionWorker, acquisition_ignores_people_outside_the_frontal_cone_then_times_out) {
  Rig rig;
  rig.params.acquire_timeout_s = 1.0;
  // Centre x 620: 300.5 px off axis = atan(300.5 / 554) = 28.5 deg > 20 deg.
  rig.detector.people = {{600, 180, 40, 120}};
  VisionWorker w = rig.make();
  ASSERT_EQ(w.command({CommandKind::kStart, false, {}}), nullptr);
  State s = State::kIdle;
  int frames = 0;
  while ((s = rig.next(w).state) != State::kStopped && frames < 100) ++frames;
  EXPECT_EQ(s, State::kStopped);
  // Entered ACQUIRE on frame 1, timeout after > 1.0 s = 31 frames at 30 FPS.
  EXPECT_NEAR(frames, 31, 1);
  EXPECT_TRUE(rig.tracker.inits.empty());
  const auto log = drain(w);
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(std::string(log.back().reason), "acquire timeout: no person confirmed in the frontal cone");
}

TEST(VisionWorker, acquisition_restarts_counting_when_the_candidate_jumps) {
  Rig rig;
  rig.params.acquire_confirm_frames = 3;
  VisionWorker w = rig.make();
  ASSERT_EQ(w.command({CommandKind::kStart, false, {}}), nullptr);
  rig.next(w);
  rig.detector.people = {{300, 180, 40, 120}};
  rig.next(w);                                    // 1
  rig.next(w);                                    // 2
  rig.detector.people = {{250, 100, 40, 120}};    // IoU 0 with the previous: a different person
  EXPECT_EQ(rig.next(w).state, State::kAcquire);  // 1 again
  EXPECT_EQ(rig.next(w).state, State::kAcquire);  // 2
  EXPECT_EQ(rig.next(w).state, State::kFollow);   // 3
  EXPECT_EQ(rig.tracker.inits.at(0), (core::Box{250, 100, 40, 120}));
}

TEST(VisionWorker, lost_target_holds_then_searches_toward_its_side_then_stops) {
  Rig rig;
  rig.params.lost_hold_s = 0.5;
  rig.params.search_timeout_s = 2.0;
  rig.reacquirer.found.reset();
  VisionWorker w = rig.make();
  ASSERT_EQ(w.command({CommandKind::kStart, true, {300, 180, 40, 120}}), nullptr);
  rig.next(w);
  // Moving right 5 px/frame (> side_velocity_px = 2), then lost.
  rig.tracker.script = {{{305, 180, 40, 120}, 0.8, 10, false},
                        {{310, 180, 40, 120}, 0.8, 10, false},
                        {{310, 180, 40, 120}, 0.1, 2, true}};
  rig.next(w);
  rig.next(w);
  const VisionOutput lost = rig.next(w);
  EXPECT_EQ(lost.state, State::kLost);
  EXPECT_EQ(lost.measurement.state, core::TargetState::kLost);
  EXPECT_EQ(lost.measurement.search_side, core::Side::kRight);
  EXPECT_EQ(lost.measurement.box, (core::Box{310, 180, 40, 120}));  // last confident box
  const double t_lost = rig.t;
  State s = State::kLost;
  double t_search = -1.0;
  while (s != State::kStopped && rig.t < 10.0) {
    s = rig.next(w).state;
    if (s == State::kSearch && t_search < 0) t_search = rig.t;
  }
  EXPECT_EQ(s, State::kStopped);
  EXPECT_NEAR(t_search - t_lost, 0.5, kDt + 1e-9);  // first frame after the hold
  EXPECT_NEAR(rig.t - t_lost, 2.0, kDt + 1e-9);     // first frame after the time-out
  EXPECT_GT(rig.reacquirer.searches, 50);           // searched on every lost frame
  // Searched on the timing-out frame too (search first, then the time-out):
  // the first frame with k / 30 > 2.0 s is k = 61.
  EXPECT_NEAR(rig.reacquirer.last_seconds_lost, 61.0 / 30.0, 1e-6);
  const auto log = drain(w);
  ASSERT_GE(log.size(), 4u);
  EXPECT_EQ(std::string(log[1].reason), "tracker reports the target lost");
  EXPECT_EQ(std::string(log[2].reason), "active search: turning right");
  EXPECT_EQ(std::string(log[3].reason), "search timeout: target not re-detected");
}

TEST(VisionWorker, the_servos_search_extension_defers_the_search_time_out) {
  // The law drove along the target's trail for a while (servo.trail_speed_m_s):
  // the time-out waits that much longer, as the law's own does.
  Rig rig;
  rig.reacquirer.found.reset();  // never re-detected
  rig.params.search_timeout_s = 2.0;
  ServoReport report;
  report.search_extension_s = 1.5;
  VisionWorker w = rig.make();
  ASSERT_EQ(w.command({CommandKind::kStart, true, {300, 180, 40, 120}}), nullptr);
  rig.next(w, report);  // starts following
  rig.tracker.script = {{{300, 180, 40, 120}, 0.8, 10, false}, {{310, 180, 40, 120}, 0.1, 2, true}};
  EXPECT_EQ(rig.next(w, report).state, State::kFollow);
  ASSERT_EQ(rig.next(w, report).state, State::kLost);
  const double t_lost = rig.t;
  State s = State::kLost;
  while (s != State::kStopped && rig.t < 10.0) s = rig.next(w, report).state;
  EXPECT_EQ(s, State::kStopped);
  EXPECT_NEAR(rig.t - t_lost, 3.5, kDt + 1e-9);  // first frame after time-out + extension
}

// A candidate that passed every rule and is being confirmed when the search
// times out may finish its confirmation (the long walk's lap 3, session 22:
// the confirming run had 15 of its 16 passes when the 8 s time-out stopped
// the search), up to search_confirm_grace_s; one that never ends still stops.
TEST(VisionWorker, a_confirmation_under_way_at_the_time_out_may_finish_it) {
  Rig rig;
  rig.params.search_timeout_s = 2.0;
  rig.params.search_confirm_grace_s = 1.0;
  VisionWorker w = rig.make();
  ASSERT_EQ(rig.start_then_play(w, {300, 180, 40, 120}, {{{300, 180, 40, 120}, 0.1, 2, true}}).state,
            State::kLost);
  const double t_lost = rig.t;
  while (rig.t - t_lost < 1.9) ASSERT_NE(rig.next(w).state, State::kStopped);
  rig.reacquirer.confirming_now = true;  // from 1.9 s: a candidate is being confirmed
  while (rig.t - t_lost < 2.4) EXPECT_EQ(rig.next(w).state, State::kSearch);  // past the 2 s time-out
  rig.reacquirer.found = core::Box{310, 180, 40, 120};                        // confirmed at 2.4 s
  EXPECT_EQ(rig.next(w).state, State::kFollow);
}

TEST(VisionWorker, a_confirmation_that_never_ends_stops_the_search_at_the_grace) {
  Rig rig;
  rig.params.search_timeout_s = 2.0;
  rig.params.search_confirm_grace_s = 1.0;
  rig.reacquirer.confirming_now = true;  // always "confirming", never found
  VisionWorker w = rig.make();
  ASSERT_EQ(rig.start_then_play(w, {300, 180, 40, 120}, {{{300, 180, 40, 120}, 0.1, 2, true}}).state,
            State::kLost);
  const double t_lost = rig.t;
  State s = State::kLost;
  while (s != State::kStopped && rig.t < 10.0) s = rig.next(w).state;
  EXPECT_EQ(s, State::kStopped);
  EXPECT_NEAR(rig.t - t_lost, 3.0, kDt + 1e-9);  // first frame after time-out + grace
}

TEST(VisionWorker, reacquired_target_resumes_following) {
  Rig rig;
  VisionWorker w = rig.make();
  const VisionOutput lost =
      rig.start_then_play(w, {100, 180, 40, 120}, {{{100, 180, 40, 120}, 0.1, 2, true}});
  EXPECT_EQ(lost.state, State::kLost);
  EXPECT_EQ(lost.measurement.search_side, core::Side::kLeft);  // left half, not moving
  rig.next(w);
  rig.reacquirer.found = core::Box{120, 180, 40, 120};
  const VisionOutput out = rig.next(w);
  EXPECT_EQ(out.state, State::kFollow);
  EXPECT_EQ(out.measurement.box, (core::Box{120, 180, 40, 120}));
}

TEST(VisionWorker, servo_safety_stop_latches_estop_until_cleared) {
  Rig rig;
  VisionWorker w = rig.make();
  ASSERT_EQ(w.command({CommandKind::kStart, true, {300, 180, 40, 120}}), nullptr);
  rig.next(w);
  const ServoReport obstacle{true, "obstacle", 0};
  EXPECT_EQ(rig.next(w, obstacle).state, State::kEstop);
  EXPECT_NE(w.command({CommandKind::kStart, true, {300, 180, 40, 120}}), nullptr);
  EXPECT_NE(w.command({CommandKind::kStop, false, {}}), nullptr);
  EXPECT_EQ(rig.next(w, obstacle).state, State::kEstop);
  EXPECT_EQ(w.command({CommandKind::kClearEstop, false, {}}), nullptr);
  EXPECT_EQ(w.state(), State::kStopped);
  // The servo has not seen the clear yet (clear_seq_applied 0 < 1): its old
  // latched report must not re-latch.
  EXPECT_EQ(rig.next(w, obstacle).state, State::kStopped);
  EXPECT_EQ(rig.next(w, ServoReport{false, nullptr, 1}).state, State::kStopped);
  // A new latch after the clear was applied does latch again.
  EXPECT_EQ(rig.next(w, ServoReport{true, "obstacle", 1}).state, State::kEstop);
  const auto log = drain(w);
  ASSERT_GE(log.size(), 2u);
  EXPECT_EQ(std::string(log[1].reason), "obstacle");
}

TEST(VisionWorker, stop_command_stops_from_follow) {
  Rig rig;
  VisionWorker w = rig.make();
  ASSERT_EQ(w.command({CommandKind::kStart, true, {300, 180, 40, 120}}), nullptr);
  rig.next(w);
  ASSERT_EQ(w.command({CommandKind::kStop, false, {}}), nullptr);
  const VisionOutput out = rig.next(w);
  EXPECT_EQ(out.state, State::kStopped);
  EXPECT_EQ(out.measurement.state, core::TargetState::kNone);
}

TEST(VisionWorker, the_search_side_is_where_the_box_left_the_image) {
  struct Case {
    const char* what;
    std::optional<core::Side> reacquirer_says;
    core::Box start;
    std::deque<track::TrackResult> script;  // a frame each, the last one a loss
    core::Side searched;
  };
  const Case cases[] = {
      // The simulator's quick scenario: the box stalled at the left edge while
      // the person walked out there; its last motion was to the right and the
      // re-acquirer (judging by motion) says right. The edge decides: left.
      {"stalled at the left edge, moving right",
       core::Side::kRight,
       {0, 180, 120, 300},
       {{{3, 180, 120, 300}, 0.8, 10, false},  // +3 px/frame > side_velocity_px 2
        {{3, 180, 120, 300}, 0.1, 2, true}},   // x 3 <= side_edge_px 4
       core::Side::kLeft},
      {"over the right edge (560 + 100 > 640), moving left 10 px/frame",
       std::nullopt,
       {560, 180, 100, 300},
       {{{550, 180, 100, 300}, 0.8, 10, false}, {{550, 180, 100, 300}, 0.1, 2, true}},
       core::Side::kRight},
      {"touching both edges: the re-acquirer decides",
       core::Side::kLeft,
       {-10, 0, 660, 480},
       {{{-10, 0, 660, 480}, 0.1, 2, true}},  // wider than the 640 px image
       core::Side::kLeft},
      {"centre out of the image (650 > 640): a loss though the tracker holds",
       std::nullopt,
       {580, 180, 40, 120},
       {{{630, 180, 40, 120}, 0.9, 12, false}},
       core::Side::kRight},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    Rig rig;
    if (c.reacquirer_says) rig.reacquirer.side = *c.reacquirer_says;
    VisionWorker w = rig.make();
    const VisionOutput out = rig.start_then_play(w, c.start, c.script);
    EXPECT_EQ(out.state, State::kLost);
    EXPECT_EQ(out.measurement.search_side, c.searched);
  }
}

TEST(VisionWorker, loss_judge_decides_and_is_started_on_each_new_target) {
  Rig rig;
  guider::testing::FakeLossJudge judge;
  VisionWorker w = rig.make_judged(judge);
  const core::Box box{300, 180, 40, 120};
  rig.start(w, box);
  ASSERT_EQ(judge.starts.size(), 1u);
  EXPECT_EQ(judge.starts[0], box);
  // The tracker's own lost flag is overruled by the judge (peak 0.5 >= 0.3)...
  rig.tracker.script = {{box, 0.5, 3, true}, {box, 0.1, 1, false}};
  EXPECT_EQ(rig.next(w).state, State::kFollow);
  // ...and a weak peak is a loss even without the flag.
  EXPECT_EQ(rig.next(w).state, State::kLost);
  EXPECT_EQ(judge.judged, 2);
  const auto log = drain(w);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(std::string(log[1].reason), "weak response");
}

TEST(VisionWorker, loss_judge_rescale_resizes_the_tracker_and_the_measurement_once) {
  Rig rig;
  guider::testing::FakeLossJudge judge;
  VisionWorker w = rig.make_judged(judge);
  const core::Box box{300, 180, 40, 120};
  rig.start(w, box);
  const core::Box smaller = core::Box::from_center(box.center(), 32, 96);  // the detector's height
  judge.rescale_to = smaller;
  const VisionOutput out = rig.next(w);
  EXPECT_EQ(out.state, State::kFollow);
  ASSERT_EQ(rig.tracker.rescales.size(), 1u);
  EXPECT_EQ(rig.tracker.rescales[0], smaller);
  ASSERT_EQ(judge.rescaled_to.size(), 1u);
  EXPECT_EQ(out.measurement.box, smaller);  // the servo sees the new size at once
  rig.next(w);
  EXPECT_EQ(rig.tracker.rescales.size(), 1u);  // once
  // A tracker that cannot rescale keeps its box and the judge is not told.
  rig.tracker.accept_rescale = false;
  judge.rescale_to = box;
  EXPECT_EQ(rig.next(w).measurement.box, smaller);
  EXPECT_EQ(rig.tracker.rescales.size(), 2u);
  EXPECT_EQ(judge.rescaled_to.size(), 1u);
}

TEST(VisionWorker, search_gets_the_rotation_since_the_loss_in_pixels) {
  Rig rig;
  VisionWorker w = rig.make();
  ASSERT_EQ(w.command({CommandKind::kStart, true, {300, 180, 40, 120}}), nullptr);
  ServoReport servo;
  servo.heading_rad = 1.0;  // the robot had turned before: only the change counts
  rig.next(w, servo);
  rig.tracker.script = {{{300, 180, 40, 120}, 0.1, 2, true}};
  EXPECT_EQ(rig.next(w, servo).state, State::kLost);  // heading 1.0 at the loss
  servo.heading_rad = 1.1;                            // turned 0.1 rad left since
  rig.next(w, servo);
  // fx 554 px at 640 px wide, frames 640 wide: 554 * 0.1 = 55.4 px, positive
  // (turning left moves the scene right).
  EXPECT_NEAR(rig.reacquirer.last_ego_px, 55.4, 1e-9);
  // A 320 px wide frame from the same camera: fx scales to 277 px.
  servo.heading_rad = 0.9;  // now 0.1 rad right of the loss heading
  rig.t += kDt;
  (void)w.process(frame_at(rig.t, ++rig.seq, 320, 240), servo, core::from_ns(0));
  EXPECT_NEAR(rig.reacquirer.last_ego_px, -27.7, 1e-9);
}

TEST(VisionWorker, tracker_gets_the_rotation_since_its_last_frame_in_pixels) {
  // The tracker's window moves with the scene the robot's turn moved
  // (tracker.ego_shift): before each update, the heading's change since the
  // tracker's last frame, as the scene shift in the image.
  Rig rig;
  VisionWorker w = rig.make();
  ASSERT_EQ(w.command({CommandKind::kStart, true, {300, 180, 40, 120}}), nullptr);
  ServoReport servo;
  servo.heading_rad = 1.0;  // init at heading 1.0: only the change counts
  rig.next(w, servo);
  EXPECT_TRUE(rig.tracker.camera_moves.empty());
  servo.heading_rad = 1.1;  // turned 0.1 rad left: 554 * 0.1 = 55.4 px, the scene moved right
  EXPECT_EQ(rig.next(w, servo).state, State::kFollow);
  ASSERT_EQ(rig.tracker.camera_moves.size(), 1u);
  EXPECT_NEAR(rig.tracker.camera_moves[0].x_px, 55.4, 1e-9);
  EXPECT_EQ(rig.tracker.camera_moves[0].y_px, 0.0);
  rig.next(w, servo);  // no turn since
  ASSERT_EQ(rig.tracker.camera_moves.size(), 2u);
  EXPECT_NEAR(rig.tracker.camera_moves[1].x_px, 0.0, 1e-9);
}

TEST(VisionWorker, search_gets_the_robot_travel_from_the_servo_report) {
  // The re-acquirer places candidates on the ground from where the robot
  // stands now: it gets the odometry's travel as the loss judge does.
  Rig rig;
  VisionWorker w = rig.make();
  ASSERT_EQ(w.command({CommandKind::kStart, true, {300, 180, 40, 120}}), nullptr);
  ServoReport servo;
  servo.travel_m = 3.0;
  rig.next(w, servo);
  rig.tracker.script = {{{300, 180, 40, 120}, 0.1, 2, true}};
  EXPECT_EQ(rig.next(w, servo).state, State::kLost);
  servo.travel_m = 5.0;  // drove 2 m during the search
  rig.next(w, servo);
  EXPECT_EQ(rig.reacquirer.searches, 1);
  EXPECT_DOUBLE_EQ(rig.reacquirer.last_travel_m, 5.0);
}

TEST(VisionWorker, lost_measurement_carries_the_candidate_being_confirmed_for_the_servo) {
  // While lost, the re-acquirer's candidate goes to the servo with the
  // frame's measurement (the search turn keeps it in view): not before the
  // loss, held for candidate_hold_s after it was last reported, moved with
  // the robot's rotation since, and not once the target is adopted.
  Rig rig;
  rig.params.candidate_hold_s = 0.18;  // 5 frames (1/30 s each) after it was seen
  VisionWorker w = rig.make();
  ASSERT_EQ(w.command({CommandKind::kStart, true, {300, 180, 40, 120}}), nullptr);
  rig.reacquirer.pending = core::Point2{450.0, 250.0};
  EXPECT_FALSE(rig.next(w).measurement.has_candidate);  // following: none
  rig.tracker.script = {{{300, 180, 40, 120}, 0.1, 2, true}};
  VisionOutput out = rig.next(w);
  ASSERT_EQ(out.state, State::kLost);
  EXPECT_FALSE(out.measurement.has_candidate);  // no search on the loss frame
  ServoReport servo;
  out = rig.next(w, servo);
  EXPECT_EQ(out.measurement.state, core::TargetState::kLost);
  ASSERT_TRUE(out.measurement.has_candidate);
  EXPECT_DOUBLE_EQ(out.measurement.candidate.x_px, 450.0);
  EXPECT_DOUBLE_EQ(out.measurement.candidate.y_px, 250.0);
  // Not reported any more: held, and the robot turned 0.1 rad right since
  // (fx 554 px): the scene, and the candidate, moved 55.4 px left.
  rig.reacquirer.pending.reset();
  servo.heading_rad = -0.1;
  for (int i = 0; i < 5; ++i) {
    out = rig.next(w, servo);
    ASSERT_TRUE(out.measurement.has_candidate) << i;
    EXPECT_NEAR(out.measurement.candidate.x_px, 450.0 - 55.4, 1e-9);
  }
  EXPECT_FALSE(rig.next(w, servo).measurement.has_candidate);  // the 6th: 0.2 s since it was seen
  rig.reacquirer.pending = core::Point2{460.0, 250.0};
  EXPECT_TRUE(rig.next(w, servo).measurement.has_candidate);
  rig.reacquirer.found = core::Box{440, 190, 40, 120};
  out = rig.next(w, servo);
  EXPECT_EQ(out.state, State::kFollow);
  EXPECT_FALSE(out.measurement.has_candidate);
}

TEST(VisionWorker, a_held_candidate_the_rotation_took_out_of_the_image_is_dropped) {
  Rig rig;
  VisionWorker w = rig.make();
  ASSERT_EQ(rig.start_then_play(w, {300, 180, 40, 120}, {{{300, 180, 40, 120}, 0.1, 2, true}}).state,
            State::kLost);
  rig.reacquirer.pending = core::Point2{600.0, 250.0};
  ServoReport servo;
  ASSERT_TRUE(rig.next(w, servo).measurement.has_candidate);
  rig.reacquirer.pending.reset();
  servo.heading_rad = 0.1;  // turned left: +55.4 px, past the right edge (640)
  EXPECT_FALSE(rig.next(w, servo).measurement.has_candidate);
}

TEST(VisionWorker, with_no_candidate_the_search_faces_the_predicted_place) {
  // The re-acquirer's prediction (search_aim) goes to the servo as the place
  // to face while no candidate is held; a candidate comes first; beyond the
  // image the prediction is its edge on that side (the turn goes that way);
  // with search_face_aim off the search sweeps (no candidate in the measurement).
  // The prediction is flagged as an aim (candidate_is_aim), a detection is not.
  for (const bool face : {true, false}) {
    Rig rig;
    rig.params.search_face_aim = face;
    VisionWorker w = rig.make();
    ASSERT_EQ(w.command({CommandKind::kStart, true, {300, 180, 40, 120}}), nullptr);
    rig.reacquirer.aim = core::Point2{500.0, 240.0};
    EXPECT_FALSE(rig.next(w).measurement.has_candidate);  // following: none
    rig.tracker.script = {{{300, 180, 40, 120}, 0.1, 2, true}};
    ASSERT_EQ(rig.next(w).state, State::kLost);
    VisionOutput out = rig.next(w);
    ASSERT_EQ(out.measurement.has_candidate, face);
    if (!face) continue;
    EXPECT_DOUBLE_EQ(out.measurement.candidate.x_px, 500.0);
    EXPECT_TRUE(out.measurement.candidate_is_aim);  // a prediction: the trail drive does not wait on it
    rig.reacquirer.pending = core::Point2{450.0, 250.0};
    out = rig.next(w);
    ASSERT_TRUE(out.measurement.has_candidate);
    EXPECT_DOUBLE_EQ(out.measurement.candidate.x_px, 450.0);
    EXPECT_FALSE(out.measurement.candidate_is_aim);  // a detection being confirmed
    rig.reacquirer.pending.reset();
    rig.reacquirer.aim = core::Point2{-300.0, 240.0};
    for (int i = 0; i < 20; ++i) out = rig.next(w);  // past candidate_hold_s 0.5 s
    ASSERT_TRUE(out.measurement.has_candidate);
    EXPECT_DOUBLE_EQ(out.measurement.candidate.x_px, 0.0);
    EXPECT_TRUE(out.measurement.candidate_is_aim);
    rig.reacquirer.aim.reset();
    out = rig.next(w);
    EXPECT_FALSE(out.measurement.has_candidate);
    EXPECT_FALSE(out.measurement.candidate_is_aim);
  }
}

TEST(VisionWorker, loss_judge_gets_the_heading_in_pixels_and_the_travel_of_each_tracked_frame) {
  // The judge keeps the heading of the frame the person was last confirmed
  // on (the gate after a no_person loss moves by the rotation since then);
  // with the travel it tells a box stalled on something still (a box still
  // in the image while the robot drives is on a target walking with it).
  Rig rig;
  guider::testing::FakeLossJudge judge;
  VisionWorker w = rig.make_judged(judge);
  ASSERT_EQ(w.command({CommandKind::kStart, true, {300, 180, 40, 120}}), nullptr);
  ServoReport servo;
  rig.next(w, servo);
  servo.heading_rad = 0.2;  // 0.2 rad left of the start: 554 * 0.2 = 110.8 px
  servo.travel_m = 1.25;
  rig.next(w, servo);
  ASSERT_EQ(judge.judged, 1);
  EXPECT_NEAR(judge.last_heading_px, 110.8, 1e-9);
  EXPECT_DOUBLE_EQ(judge.last_travel_m, 1.25);
  servo.heading_rad = -0.1;  // a 320 px wide frame: fx 277 px, 277 * -0.1 = -27.7 px
  rig.t += kDt;
  (void)w.process(frame_at(rig.t, ++rig.seq, 320, 240), servo, core::from_ns(0));
  EXPECT_NEAR(judge.last_heading_px, -27.7, 1e-9);
}

}  // namespace
}  // namespace followd::guider
