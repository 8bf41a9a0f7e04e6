// SPDX-License-Identifier: Apache-2.0
// Closed-loop behaviour against the kinematic plant (issue 5 "How it is checked").
#include <gtest/gtest.h>

#include <cstdio>

#include "closed_loop.hpp"

using namespace followd;
using namespace followd::servo;
using namespace followd::servo::test;

namespace {
void print(const char* name, const LoopTrace& t) {
  std::printf("%s: final %.3f m, min %.3f m, max %.3f m, centre %.2f px, max bearing %.3f rad\n", name,
              t.final_distance_m, t.min_distance_m, t.max_distance_m, t.final_center_px,
              t.max_abs_bearing_rad);
}
}  // namespace

TEST(ClosedLoop, standing_person_4m_ahead_1m_aside_converges_to_follow_distance) {
  // Robot at the origin heading +x; person at (4, 1): 4.12 m away, 14 deg to
  // the left. The default camera (0.9 m high, 47 deg vertical FOV) cuts the
  // feet off from 2.08 m on, so the last part runs in close-range mode.
  ClosedLoop loop(LoopSetup{}, Pose2{}, plant::Person{4.0, 1.0});
  const LoopTrace t = loop.run(25.0, stand_still());
  print("standing", t);
  EXPECT_NEAR(t.final_distance_m, 2.0, 0.05);
  EXPECT_LE(t.final_center_px, 2.0);
  EXPECT_GE(t.min_distance_m, 2.0 - 0.5);  // never overshoots beyond the band
  EXPECT_GT(loop.limit_checks(), 2000);
}

namespace {
// Person starts 2 m ahead at rest and speeds up at 0.7 m/s^2 (a brisk human
// start); the robot must keep 2 m +- 0.5 m throughout.
LoopTrace follow(const PersonMotion& motion, const char* name, double seconds = 40.0) {
  ClosedLoop loop(LoopSetup{}, Pose2{}, plant::Person{2.0, 0.0});
  const LoopTrace t = loop.run(seconds, motion);
  print(name, t);
  // Only the first 4 steps stop (no measurement yet: the first frame arrives
  // after the 40 ms vision latency).
  EXPECT_LE(t.stop_steps, 4) << name;
  EXPECT_EQ(loop.wheel_scaled_steps(), 0) << name;  // default gains never need the last resort
  return t;
}
void expect_in_band(const LoopTrace& t) {
  EXPECT_GE(t.min_distance_m, 1.5);
  EXPECT_LE(t.max_distance_m, 2.5);
}
}  // namespace

TEST(ClosedLoop, follows_a_person_walking_straight_at_paper_pace) {
  expect_in_band(follow(walk_straight(0.35), "straight 0.35"));
}

TEST(ClosedLoop, follows_a_person_walking_straight_at_1_2_m_s) {
  expect_in_band(follow(walk_straight(1.2), "straight 1.2"));
}

TEST(ClosedLoop, follows_a_person_walking_a_circle_at_paper_pace) {
  expect_in_band(follow(walk_circle(0.35, 5.0), "circle r5 0.35"));
}

TEST(ClosedLoop, follows_a_person_walking_a_circle_at_1_2_m_s) {
  // One lap of radius 5 m at 1.2 m/s takes 26 s; 40 s is one and a half.
  expect_in_band(follow(walk_circle(1.2, 5.0), "circle r5 1.2"));
}

TEST(ClosedLoop, gain_sweep_stays_stable) {
  // k1 over 0.5..4.5 /s (1/6 to 1.5 x the default 3), k2 over 0..0.8 k1:
  // standing and walking at the paper's pace must settle inside the band and
  // stop moving relative to the person (the last 5 s vary by under 5 cm),
  // limits asserted every step. Measured beyond this range: k1 = 6 with
  // k2 = 4.8 keeps a 5.2 cm limit cycle behind the walking person.
  long scaled = 0;
  for (const double k1 : {0.5, 1.0, 2.0, 3.0, 4.5}) {
    for (const double ratio : {0.0, 0.4, 0.8}) {
      LoopSetup setup;
      setup.servo.gain_p = k1;
      setup.servo.gain_i = ratio * k1;
      for (const bool walking : {false, true}) {
        ClosedLoop loop(setup, Pose2{}, walking ? plant::Person{2.0, 0.0} : plant::Person{4.0, 1.0});
        const PersonMotion motion = walking ? walk_straight(0.35) : stand_still();
        (void)loop.run(25.0, motion);
        scaled += loop.wheel_scaled_steps();
        const LoopTrace tail = loop.run(5.0, motion);
        ASSERT_FALSE(HasFatalFailure()) << "k1 " << k1 << " k2 " << ratio * k1;
        EXPECT_GE(tail.min_distance_m, 1.5) << "k1 " << k1 << " k2 " << ratio * k1 << " walking " << walking;
        // P only (k2 = 0) behind a walking person lags by v/k1 (0.7 m at
        // k1 = 0.5): a property of the law, not instability; the band is
        // asserted with an integral.
        if (!walking || ratio > 0.0) {
          EXPECT_LE(tail.max_distance_m, 2.5)
              << "k1 " << k1 << " k2 " << ratio * k1 << " walking " << walking;
        }
        EXPECT_LT(tail.max_distance_m - tail.min_distance_m, 0.05)
            << "k1 " << k1 << " k2 " << ratio * k1 << " walking " << walking;
      }
    }
  }
  std::printf("gain sweep: %ld steps scaled to the wheel limit (rate limits waived there)\n", scaled);
}
