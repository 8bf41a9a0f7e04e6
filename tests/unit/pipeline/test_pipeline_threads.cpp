// SPDX-License-Identifier: Apache-2.0
// The threaded pipeline (four threads, ring + mailboxes) on fakes: a start
// command is followed, the servo loop runs, records flow, and shut_down()
// commands zero and deactivates. Run under TSan by the tsan preset.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "app/pipeline.hpp"
#include "fake_camera.hpp"
#include "fake_guider.hpp"
#include "guider/servo_law.hpp"
#include "hal/sim/sim_drive.hpp"
#include "hal/sim/stepped_clock.hpp"

namespace followd::app {
namespace {

using std::chrono::milliseconds;
constexpr core::Duration kServoPeriod = milliseconds(10);  // 100 Hz, the shipped fl-servo rate

class FixedRange final : public hal::RangeSensor {
 public:
  hal::Status configure() override { return hal::Status::kOk; }
  hal::Status activate() override { return hal::Status::kOk; }
  hal::Status deactivate() override { return hal::Status::kOk; }
  [[nodiscard]] std::size_t sensor_count() const override { return 1; }
  hal::Status measure(std::size_t, core::RangeReading& out) override {
    out = {range_m, true, core::MonotonicClock::now(), 0};
    return hal::Status::kOk;
  }
  double range_m = 3.0;
};

struct Rig {
  hal::MonotonicSystemClock clock;
  testing::FakeCamera camera{clock, 100000, milliseconds(5)};  // 200 FPS: stresses the ring
  hal::sim::SimDrive drive{clock};
  FixedRange range;
  testing::FakeGuider g;
  Pipeline pipeline{g.dp, {camera, drive, &range, clock}, g.vision, g.stage, kServoPeriod};
};

template <class Pred>
bool eventually(Pred pred, milliseconds timeout = milliseconds(5000)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(milliseconds(5));
  }
  return pred();
}

TEST(PipelineThreads, follows_a_started_target_and_shuts_down_to_zero) {
  Rig rig;
  std::string error;
  ASSERT_TRUE(rig.pipeline.bring_up(error)) << error;
  std::vector<core::RtReport> reports;
  rig.pipeline.start_threads(rig.g.dp.threads, /*realtime=*/false, reports);
  ASSERT_EQ(reports.size(), 4u);
  EXPECT_NE(reports[0].summary.find("fl-capture"), std::string::npos);

  EXPECT_EQ(rig.pipeline.command({guider::CommandKind::kStart, true, {60, 30, 20, 50}}), nullptr);
  EXPECT_TRUE(eventually([&] { return rig.pipeline.status().vision.state == guider::State::kFollow; }));
  // The FakeLaw drives 5 rad/s per wheel while following.
  EXPECT_TRUE(eventually([&] { return rig.pipeline.status().servo.wheels.left_rad_s == 5.0; }));
  EXPECT_TRUE(eventually([&] { return rig.pipeline.status().range_readings > 2; }));
  EXPECT_TRUE(rig.pipeline.heartbeats_fresh(rig.clock.now(), milliseconds(500)));

  // Records flow to the control thread; sequence numbers only go up.
  FrameRecord r;
  std::uint64_t records = 0;
  std::uint64_t last = 0;
  bool increasing = true;
  eventually([&] {
    while (rig.pipeline.pop_record(r)) {
      if (records > 0 && r.frame_seq <= last) increasing = false;
      last = r.frame_seq;
      ++records;
    }
    return records > 20;
  });
  EXPECT_GT(records, 20u);
  EXPECT_TRUE(increasing);

  const ShutdownReport s = rig.pipeline.shut_down();
  EXPECT_TRUE(s.drives_confirmed) << s.summary;
  EXPECT_EQ(rig.drive.last_command(), (core::WheelCommand{0.0, 0.0}));
  EXPECT_FALSE(rig.drive.active());
  EXPECT_TRUE(rig.camera.deactivated());
  const PipelineStatus st = rig.pipeline.status();
  EXPECT_GT(st.servo_cycles, 10u);
  EXPECT_GT(st.frames_processed, 10u);
}

TEST(PipelineThreads, stalled_thread_makes_heartbeats_stale) {
  Rig rig;
  std::string error;
  ASSERT_TRUE(rig.pipeline.bring_up(error)) << error;
  std::vector<core::RtReport> reports;
  rig.pipeline.start_threads(rig.g.dp.threads, false, reports);
  ASSERT_TRUE(eventually([&] { return rig.pipeline.heartbeats_fresh(rig.clock.now(), milliseconds(200)); }));
  // Judged 1 s in the future with a 200 ms limit, every thread is stale;
  // the first one named is the capture thread (table order).
  EXPECT_FALSE(rig.pipeline.heartbeats_fresh(rig.clock.now() + milliseconds(1000), milliseconds(200)));
  EXPECT_EQ(rig.pipeline.stale_thread(rig.clock.now() + milliseconds(1000), milliseconds(200)), "fl-capture");
  (void)rig.pipeline.shut_down();
}

TEST(PipelineThreads, refused_command_changes_nothing) {
  Rig rig;
  std::string error;
  ASSERT_TRUE(rig.pipeline.bring_up(error)) << error;
  EXPECT_NE(rig.pipeline.command({guider::CommandKind::kClearEstop, false, {}}), nullptr);
  EXPECT_NE(rig.pipeline.command({guider::CommandKind::kStart, false, {}}), nullptr);  // no detector
  for (int i = 0; i < 20; ++i) (void)rig.pipeline.step();
  EXPECT_EQ(rig.pipeline.status().vision.state, guider::State::kIdle);
  (void)rig.pipeline.shut_down();
}

// Stepped mode, serial or pipelined (set_pipelined_vision): the frames of a
// 30 ms camera with a scripted tracker; returns one record per frame.
std::vector<FrameRecord> stepped_records(bool pipelined) {
  hal::sim::SteppedClock clock;
  testing::FakeCamera camera{clock, 12, milliseconds(30)};
  hal::sim::SimDrive drive{clock};
  testing::FakeGuider g;
  for (int i = 1; i <= 12; ++i)  // a box moving 5 px a frame, so frames are told apart by it
    g.tracker.script.push_back({{60.0 + 5.0 * i, 30, 20, 50}, 0.9, 12.0, false});
  Pipeline pipeline{g.dp, {camera, drive, nullptr, clock}, g.vision, g.stage, kServoPeriod};
  pipeline.set_pipelined_vision(pipelined);
  std::string error;
  EXPECT_TRUE(pipeline.bring_up(error)) << error;
  EXPECT_EQ(pipeline.command({guider::CommandKind::kStart, true, {60, 30, 20, 50}}), nullptr);
  std::vector<FrameRecord> out;
  for (int i = 0; i < 50; ++i) {  // 50 servo periods of 10 ms: all 12 frames (0..330 ms) and more
    (void)pipeline.step();
    FrameRecord r;
    while (pipeline.pop_record(r)) out.push_back(r);
  }
  (void)pipeline.shut_down();
  return out;
}

TEST(PipelineThreads, pipelined_stepping_gives_the_same_measurements_one_frame_later) {
  const std::vector<FrameRecord> serial = stepped_records(false);
  const std::vector<FrameRecord> pipelined = stepped_records(true);
  // Serial: all 12 frames, each acted on at the step that grabbed it (frame 0
  // is due at activation, grabbed at the first step 10 ms later; the others
  // fall on a step). Pipelined: frame k acts at the step that grabs frame
  // k+1; the last frame has no successor, so it never reaches the servo.
  ASSERT_EQ(serial.size(), 12u);
  ASSERT_EQ(pipelined.size(), 11u);
  for (std::size_t k = 0; k < pipelined.size(); ++k) {
    EXPECT_EQ(serial[k].frame_seq, pipelined[k].frame_seq);
    EXPECT_EQ(serial[k].capture, pipelined[k].capture);
    EXPECT_EQ(serial[k].command - serial[k].capture, core::Duration(milliseconds(k == 0 ? 10 : 0)))
        << "frame " << k;
    EXPECT_EQ(pipelined[k].command, serial[k + 1].command) << "frame " << k;
    EXPECT_EQ(serial[k].state, pipelined[k].state);
    EXPECT_EQ(serial[k].measurement.box.x_px, pipelined[k].measurement.box.x_px) << "frame " << k;
  }
}

}  // namespace
}  // namespace followd::app
