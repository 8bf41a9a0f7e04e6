// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/geometry.hpp"
#include "core/time.hpp"

using namespace followd::core;

TEST(Box, iou_of_identical_boxes_is_one) {
  const Box b{10, 20, 30, 40};
  EXPECT_DOUBLE_EQ(iou(b, b), 1.0);
}

TEST(Box, iou_of_half_overlap) {
  // Two 10x10 boxes shifted by 5 px: intersection 50, union 150.
  EXPECT_NEAR(iou(Box{0, 0, 10, 10}, Box{5, 0, 10, 10}), 50.0 / 150.0, 1e-12);
}

TEST(Box, iou_of_disjoint_or_invalid_is_zero) {
  EXPECT_EQ(iou(Box{0, 0, 10, 10}, Box{20, 20, 5, 5}), 0.0);
  EXPECT_EQ(iou(Box{0, 0, 0, 10}, Box{0, 0, 10, 10}), 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(iou(Box{nan, 0, 10, 10}, Box{0, 0, 10, 10}), 0.0);
}

TEST(Box, intersection_is_the_overlap_rectangle) {
  // x: [0,10] & [4,20] = [4,10]; y: [0,10] & [-5,3] = [0,3].
  EXPECT_EQ(intersection(Box{0, 0, 10, 10}, Box{4, -5, 16, 8}), (Box{4, 0, 6, 3}));
}

TEST(Box, intersection_clips_a_box_to_the_image) {
  // A 60x40 box hanging 20 px off the left and 10 px off the bottom of a
  // 320x240 image keeps its 40x30 inside part.
  EXPECT_EQ(intersection(Box{-20, 210, 60, 40}, Box{0, 0, 320, 240}), (Box{0, 210, 40, 30}));
}

TEST(Box, intersection_of_disjoint_boxes_is_empty) {
  EXPECT_FALSE(intersection(Box{0, 0, 10, 10}, Box{20, 0, 10, 10}).valid());
  EXPECT_EQ(intersection(Box{0, 0, 10, 10}, Box{20, 0, 10, 10}).area_px2(), 0.0);
  // Touching edges share no area either.
  EXPECT_FALSE(intersection(Box{0, 0, 10, 10}, Box{10, 0, 10, 10}).valid());
}

TEST(Box, center_and_from_center_round_trip) {
  const Box b = Box::from_center({100.0, 50.0}, 20.0, 40.0);
  EXPECT_DOUBLE_EQ(b.x_px, 90.0);
  EXPECT_DOUBLE_EQ(b.y_px, 30.0);
  EXPECT_DOUBLE_EQ(b.center().x_px, 100.0);
  EXPECT_DOUBLE_EQ(b.center().y_px, 50.0);
}

TEST(MonotonicClock, never_goes_back_and_converts) {
  const Timestamp a = MonotonicClock::now();
  const Timestamp b = MonotonicClock::now();
  EXPECT_LE(a, b);
  EXPECT_EQ(to_ns(from_ns(123456789)), 123456789);
  EXPECT_DOUBLE_EQ(to_seconds(from_seconds(0.25)), 0.25);
}
