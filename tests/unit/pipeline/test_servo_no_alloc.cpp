// SPDX-License-Identifier: Apache-2.0
// The servo loop allocates no heap memory after start-up: every operator new
// during 2000 servo ticks (real control law, simulated drive, mailboxes,
// histograms, record ring) is counted, and the count must be zero.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <new>

#include "../guider/fakes.hpp"
#include "app/pipeline.hpp"
#include "fake_camera.hpp"
#include "guider/servo_law.hpp"
#include "hal/sim/sim_drive.hpp"
#include "hal/sim/stepped_clock.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<std::uint64_t> g_allocations{0};
}  // namespace

// Replacement global allocation functions (count while armed, then malloc).
void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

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
  Pipeline p(dp, {camera, drive, nullptr, clock}, vision, stage);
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
      g_allocations.store(0);
      g_counting.store(true);
      const guider::ServoOutput out = p.servo_tick(clock.now());
      g_counting.store(false);
      servo_allocations += g_allocations.load();
      ++ticks;
      if (out.mode == guider::MotionMode::kFollow) ++following;
    }
  }
  EXPECT_EQ(ticks, 600u);
  EXPECT_EQ(following, ticks);  // the law ran its follow path, not only the stop path
  EXPECT_EQ(servo_allocations, 0u);
  // And the counter works: one allocation while armed is seen.
  g_allocations.store(0);
  g_counting.store(true);
  auto* probe = new int(1);
  g_counting.store(false);
  delete probe;
  EXPECT_EQ(g_allocations.load(), 1u);
}

}  // namespace
}  // namespace followd::app
