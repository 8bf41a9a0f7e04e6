// SPDX-License-Identifier: Apache-2.0
// Controller::step allocates no heap memory: every operator new (global
// replacement, tests/support) is counted around a run of steps that visits
// every mode.
#include <gtest/gtest.h>

#include "servo/controller.hpp"
#include "servo/testing/plant.hpp"
#include "support/counting_allocator.hpp"

using namespace followd;
using namespace followd::servo;

TEST(ServoAlloc, step_allocates_no_heap_memory) {
  const core::CameraParams cam;
  Controller ctl(ServoParams{}, cam, core::RobotParams{});
  core::RangeReading ranges[2] = {{3.0, true, {}, 0}, {0.3, true, {}, 1}};
  StepInput in;
  Pose2 robot{};
  const plant::Person person{4.0, 1.0};
  long steps = 0;
  const std::uint64_t during = followd::testing::count_allocations([&] {
    for (int i = 0; i < 3000; ++i) {
      const double t = 1.0 + 0.01 * i;
      in.now = core::Timestamp{} + core::from_seconds(t);
      in.intent = i < 1000 ? Intent::kFollow : i < 2000 ? Intent::kSearch : Intent::kFollow;
      const auto box = plant::observe_box(robot, cam, person);
      core::Measurement m;
      m.state = box ? core::TargetState::kTracking : core::TargetState::kLost;
      if (box) m.box = *box;
      m.capture_stamp = in.now;
      in.measurement = m;
      in.ego_motion = core::Twist{0.3, 0.1};
      in.drive_feedback = core::Twist{0.3, 0.1};
      ranges[0].stamp = in.now;
      ranges[1].stamp = in.now;
      // The near obstacle appears for the last third (protective stop path).
      in.ranges = {ranges, i < 2000 ? 1u : 2u};
      const StepOutput out = ctl.step(in);
      robot = integrate_odometry(robot, out.twist, 0.01);
      ++steps;
    }
  });
  EXPECT_EQ(during, 0u) << "over " << steps << " steps";
}

TEST(ServoAlloc, the_counter_sees_allocations) {
  // Guards the test above against a replacement that is not linked in.
  // A direct call: not elidable like a new-expression.
  const std::uint64_t n = followd::testing::count_allocations([] { ::operator delete(::operator new(16)); });
  EXPECT_EQ(n, 1u);
}
