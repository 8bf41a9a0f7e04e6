// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <vector>

#include "core/statistics.hpp"

using followd::core::percentile;

TEST(Percentile, median_of_an_odd_series_is_its_middle_value) {
  // Sorted: 1 2 3 4 5; rank 0.5 * 4 = 2 -> 3.
  EXPECT_DOUBLE_EQ(percentile({5, 1, 4, 2, 3}, 0.5), 3.0);
}

TEST(Percentile, median_of_an_even_series_is_the_upper_middle_value) {
  // Sorted: 10 20 30 40; rank 0.5 * 3 = 1.5, rounded to 2 -> 30.
  EXPECT_DOUBLE_EQ(percentile({40, 10, 30, 20}, 0.5), 30.0);
}

TEST(Percentile, p95_of_a_hundred_rounds_to_the_nearest_rank) {
  // Values 0..99; rank 0.95 * 99 = 94.05 -> 94.
  std::vector<double> v;
  for (int i = 99; i >= 0; --i) v.push_back(i);
  EXPECT_DOUBLE_EQ(percentile(v, 0.95), 94.0);
}

TEST(Percentile, ends_are_minimum_and_maximum_and_out_of_range_q_is_clamped) {
  const std::vector<double> v{3, -2, 7};
  EXPECT_DOUBLE_EQ(percentile(v, 0.0), -2.0);
  EXPECT_DOUBLE_EQ(percentile(v, 1.0), 7.0);
  EXPECT_DOUBLE_EQ(percentile(v, -1.0), -2.0);
  EXPECT_DOUBLE_EQ(percentile(v, 2.0), 7.0);
}

TEST(Percentile, empty_series_gives_zero) { EXPECT_DOUBLE_EQ(percentile({}, 0.5), 0.0); }
