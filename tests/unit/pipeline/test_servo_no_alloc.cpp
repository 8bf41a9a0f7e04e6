// SPDX-License-Identifier: Apache-2.0
// The servo loop allocates no heap memory after start-up: every operator new
// during 600 servo ticks (real control law, simulated drive, mailboxes,
// histograms, record ring) is counted, and the count must be zero.
#include <gtest/gtest.h>

#include <chrono>

#include "../guider/fakes.hpp"
#include "app/pipeline.hpp"
#include "fake_camera.hpp"
#include "guider/servo_law.hpp"
#include "hal/sim/sim_drive.hpp"
#include "hal/sim/stepped_clock.hpp"
#include "support/counting_allocator.hpp"

namespace followd::app {
namespace {

using std::chrono::milliseconds;

TEST(ServoLoop, allocates_no_heap_memory_after_start_up) {
  hal::sim::SteppedClock clock;
  testing::FakeCamera camera(clock, 1000, milliseconds(33));
  hal::sim::SimDrive drive(clock);
  guider::testing::FakeTracker tracker;
  const guider::GuiderParams gp;
  const core::CameraParams cam;
  guider::VisionWorker vision(gp, cam, guider::VisionParts{tracker});
  guider::ServoControllerLaw law(servo::ServoParams{}, cam, core::RobotParams{});
  guider::ServoStage stage(gp, law);
  DaemonParams dp;
  Pipeline p(dp, {camera, drive, nullptr, clock}, vision, stage, law.controller().period());
  std::string error;
  ASSERT_TRUE(p.bring_up(error)) << error;
  ASSERT_EQ(p.command({guider::CommandKind::kStart, true, {60, 30, 20, 50}}), nullptr);

  std::uint64_t servo_allocations = 0;
  std::uint64_t ticks = 0;
  std::uint64_t following = 0;
  for (int frame = 0; frame < 200; ++frame) {
    // Vision (not the servo loop: the tracker may allocate) on its own.
    auto f = camera.grab(milliseconds(40));
    ASSERT_TRUE(f);
    p.process_frame(*f);
    // Then ~3 servo periods until the next frame, counted.
    for (int k = 0; k < 3; ++k) {
      clock.advance(milliseconds(10));
      guider::ServoOutput out;
      servo_allocations += followd::testing::count_allocations([&] { out = p.servo_tick(clock.now()); });
      ++ticks;
      if (out.mode == guider::MotionMode::kFollow) ++following;
    }
  }
  EXPECT_EQ(ticks, 600u);
  EXPECT_EQ(following, ticks);  // the law ran its follow path, not only the stop path
  EXPECT_EQ(servo_allocations, 0u);
  // And the counter works: one allocation while armed is seen.
  int* probe = nullptr;
  EXPECT_EQ(followd::testing::count_allocations([&] { probe = new int(1); }), 1u);
  delete probe;
}

}  // namespace
}  // namespace followd::app
