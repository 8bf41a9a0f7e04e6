// SPDX-License-Identifier: Apache-2.0
#include <cmath>

#include <gtest/gtest.h>

#include "synthetic.hpp"
#include "track/scale_filter.hpp"

namespace followd::track {
namespace {

using test::compose;
using test::texture;

// A textured 40x90 px target over a differently textured background, drawn at
// `scale` times its size around the same centre (320, 240).
cv::Mat scene_at(double scale) {
  static const cv::Mat background = texture({640, 480}, 1, 3.0);
  static const cv::Mat target = texture({40, 90}, 2, 2.0);
  const double w = 40.0 * scale;
  const double h = 90.0 * scale;
  return compose(background, target, {320.0 - w / 2.0, 240.0 - h / 2.0, w, h});
}

constexpr core::Point2 kCentre{320.0, 240.0};
const cv::Size2d kTarget{40.0, 90.0};

TEST(ScaleFilter, finds_no_change_on_the_training_frame) {
  ScaleFilter filter;
  filter.init(scene_at(1.0), kCentre, kTarget, ScaleFilterConfig{});
  filter.observe(scene_at(1.0), kCentre, kTarget);
  EXPECT_NEAR(filter.estimate(kTarget), 1.0, 0.01);
}

// Fraction of the change `truth` (relative scale) that `estimate` recovered, in log scale.
double recovered(double estimate, double truth) { return std::log(estimate) / std::log(truth); }

// The target drawn 1.08x (two scale steps of 1.04) larger / smaller than
// trained. One estimate goes the right way but not the whole way: the Hann
// window along the scale axis weights the outer samples less and pulls the
// parabola's vertex toward the middle (measured 0.57 / 0.54 of the change,
// same before and after the DFT rewrite); never beyond the change. A filter
// blind to scale answers 1.0 (0 of the change).
void expect_part_of_a_two_step_change_recovered_both_ways(const ScaleFilterConfig& cfg) {
  ScaleFilter filter;
  filter.init(scene_at(1.0), kCentre, kTarget, cfg);
  for (const double truth : {1.08, 1.0 / 1.08}) {
    filter.observe(scene_at(truth), kCentre, kTarget);
    const double r = recovered(filter.estimate(kTarget), truth);
    EXPECT_GT(r, 0.4) << "truth " << truth;
    EXPECT_LT(r, 1.05) << "truth " << truth;
  }
}

TEST(ScaleFilter, one_estimate_recovers_part_of_a_two_step_change_both_ways) {
  expect_part_of_a_two_step_change_recovered_both_ways(ScaleFilterConfig{});
}

// The tracker's loop (estimate, take the factor, learn at the new size with
// rate 0.025, the tracker's before session 9) converges on the 1.08x target: the part left after
// one frame (~0.45) shrinks by about that factor per frame, so after 10
// frames it is < 1 % of the size.
TEST(ScaleFilter, repeated_estimates_converge_on_the_new_size) {
  ScaleFilter filter;
  filter.init(scene_at(1.0), kCentre, kTarget, ScaleFilterConfig{});
  const cv::Mat frame = scene_at(1.08);
  cv::Size2d size = kTarget;
  for (int k = 0; k < 10; ++k) {
    filter.observe(frame, kCentre, size);
    const double f = filter.estimate(size);
    size = {size.width * f, size.height * f};
    filter.learn(size, 0.025);
  }
  EXPECT_NEAR(size.height / kTarget.height, 1.08, 0.01);
}

// Learning at the new size re-centres the filter there: after learning the
// 1.08x frame at 1.08x the target size, that frame reads as no change.
TEST(ScaleFilter, learning_at_the_new_size_recentres_the_filter) {
  ScaleFilter filter;
  filter.init(scene_at(1.0), kCentre, kTarget, ScaleFilterConfig{});
  const cv::Size2d grown{kTarget.width * 1.08, kTarget.height * 1.08};
  filter.observe(scene_at(1.08), kCentre, grown);
  filter.learn(grown, 1.0);
  EXPECT_NEAR(filter.estimate(grown), 1.0, 0.01);
}

// Samples that stretch the height only (TrackerParams::scale_width_share 0)
// follow a change of the whole target's size as the joint ones do.
TEST(ScaleFilter, height_only_samples_recover_part_of_a_two_step_change_both_ways) {
  ScaleFilterConfig cfg;
  cfg.width_share = 0.0;
  expect_part_of_a_two_step_change_recovered_both_ways(cfg);
}

}  // namespace
}  // namespace followd::track
