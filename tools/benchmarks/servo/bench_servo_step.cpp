// SPDX-License-Identifier: Apache-2.0
// One servo step (IBVS PI law, limits, safety) in microseconds:
//   build/bin/bench_servo
#include <benchmark/benchmark.h>

#include "servo/controller.hpp"
#include "servo/testing/plant.hpp"

using namespace followd;
using namespace followd::servo;

namespace {

void run(benchmark::State& state, const Pose2& robot, const plant::Person& person, bool distortion) {
  core::CameraParams cam;
  if (distortion) {
    cam.k1 = -0.28;  // the undistortion iterations are the per-corner cost
    cam.k2 = 0.09;
  }
  Controller ctl(ServoParams{}, cam, core::RobotParams{});
  core::Measurement m;
  m.state = core::TargetState::kTracking;
  m.box = *plant::observe_box(robot, cam, person);
  const core::RangeReading ranges[2] = {{3.5, true, {}, 0}, {4.0, true, {}, 1}};
  StepInput in;
  in.intent = Intent::kFollow;
  in.ego_motion = core::Twist{0.5, 0.1};
  in.drive_feedback = core::Twist{0.5, 0.1};
  double t = 1.0;
  for (auto _ : state) {
    t += 0.01;
    in.now = core::Timestamp{} + core::from_seconds(t);
    m.capture_stamp = in.now - core::from_seconds(0.04);
    m.frame_seq = static_cast<std::uint64_t>(t * 30.0);  // a new frame every ~3 steps
    in.measurement = m;
    core::RangeReading r[2] = {ranges[0], ranges[1]};
    r[0].stamp = in.now;
    r[1].stamp = in.now;
    in.ranges = {r, 2};
    benchmark::DoNotOptimize(ctl.step(in));
  }
  // Rate of (iterations * 1e-6) inverted = microseconds per step.
  state.counters["step_us"] = benchmark::Counter(static_cast<double>(state.iterations()) * 1e-6,
                                                 benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_ServoStep_Follow(benchmark::State& s) { run(s, {}, {4.0, 0.5}, false); }
void BM_ServoStep_FollowDistorted(benchmark::State& s) { run(s, {}, {4.0, 0.5}, true); }
void BM_ServoStep_CloseRange(benchmark::State& s) { run(s, {}, {1.5, 0.1}, false); }

}  // namespace

BENCHMARK(BM_ServoStep_Follow);
BENCHMARK(BM_ServoStep_FollowDistorted);
BENCHMARK(BM_ServoStep_CloseRange);
