// SPDX-License-Identifier: Apache-2.0
// The virtual camera of followd-eval --long-term makes real out-of-view events.
#include <gtest/gtest.h>

#include "long_term.hpp"

namespace followd::eval {
namespace {

// A target 30x80 px walking slowly right across a 400x300 frame.
std::vector<core::Box> walker(int frames) {
  std::vector<core::Box> truth;
  for (int i = 0; i < frames; ++i) truth.push_back({60.0 + 0.5 * i, 100.0, 30.0, 80.0});
  return truth;
}

TEST(LongTermCamera, events_keep_the_target_fully_outside_for_k_frames_then_bring_it_back) {
  LongTermOptions opt;
  opt.absent_frames = 12;
  const auto truth = walker(300);
  const auto plan = plan_camera(truth, {400, 300}, opt, 7);
  ASSERT_EQ(plan.crop_w, 240);  // 60 % of 400
  ASSERT_FALSE(plan.events.empty());
  for (const auto& ev : plan.events) {
    ASSERT_GE(ev.absent_begin, ev.pan_start);
    EXPECT_EQ(ev.absent_end - ev.absent_begin, 12);
    for (int t = ev.absent_begin; t < ev.absent_end; ++t) {
      const auto& b = truth[static_cast<std::size_t>(t)];
      const int o = plan.offset_px[static_cast<std::size_t>(t)];
      EXPECT_TRUE(b.right_px() <= o || b.x_px >= o + plan.crop_w) << "frame " << t;
    }
    ASSERT_GT(ev.back_in_view, ev.absent_end - 1);
    const auto& b = truth[static_cast<std::size_t>(ev.back_in_view)];
    const int o = plan.offset_px[static_cast<std::size_t>(ev.back_in_view)];
    EXPECT_TRUE(b.x_px >= o && b.right_px() <= o + plan.crop_w);
  }
  for (int o : plan.offset_px) {
    EXPECT_GE(o, 0);
    EXPECT_LE(o, 400 - plan.crop_w);
  }
}

TEST(LongTermCamera, same_seed_same_events_other_seed_other_events) {
  LongTermOptions opt;
  const auto truth = walker(400);
  const auto a = plan_camera(truth, {400, 300}, opt, 1);
  const auto b = plan_camera(truth, {400, 300}, opt, 1);
  EXPECT_EQ(a.offset_px, b.offset_px);
  bool differs = false;
  for (std::uint64_t seed = 2; seed < 6 && !differs; ++seed)
    differs = plan_camera(truth, {400, 300}, opt, seed).offset_px != a.offset_px;
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace followd::eval
