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
