// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <chrono>

#include "core/histogram.hpp"
#include "core/periodic.hpp"

namespace followd::core {
namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;

TEST(PeriodicSchedule, deadlines_are_absolute_so_lateness_does_not_accumulate) {
  const Timestamp t0 = from_ns(1'000'000'000);
  PeriodicSchedule s(milliseconds(10), t0);
  // Wake 1 ms late every cycle: deadlines stay at t0 + k*10 ms, each tick
  // reports 1 ms lateness, never an overrun.
  for (int k = 1; k <= 100; ++k) {
    ASSERT_EQ(s.deadline(), t0 + milliseconds(10 * k));
    const Tick t = s.wake(s.deadline() + milliseconds(1));
    EXPECT_EQ(t.lateness, milliseconds(1));
    EXPECT_EQ(t.skipped, 0u);
  }
  EXPECT_EQ(s.overruns(), 0u);
  EXPECT_EQ(s.cycles(), 100u);
}

TEST(PeriodicSchedule, a_long_stall_counts_one_overrun_and_skips_forward) {
  const Timestamp t0 = from_ns(0);
  PeriodicSchedule s(milliseconds(10), t0);
  // Deadline 10 ms, woken at 45 ms: the 20, 30 and 40 ms deadlines are past,
  // so 3 periods are skipped and the next deadline is 50 ms (not 20 ms).
  const Tick t = s.wake(t0 + milliseconds(45));
  EXPECT_EQ(t.deadline, t0 + milliseconds(10));
  EXPECT_EQ(t.lateness, milliseconds(35));
  EXPECT_EQ(t.skipped, 3u);
  EXPECT_EQ(s.overruns(), 1u);
  EXPECT_EQ(s.deadline(), t0 + milliseconds(50));
}

TEST(PeriodicSchedule, waking_exactly_on_the_next_deadline_is_an_overrun) {
  PeriodicSchedule s(milliseconds(10), from_ns(0));
  // Woken at 20 ms for the 10 ms deadline: the 20 ms cycle is being missed.
  const Tick t = s.wake(from_ns(0) + milliseconds(20));
  EXPECT_EQ(t.skipped, 1u);
  EXPECT_EQ(s.deadline(), from_ns(0) + milliseconds(30));
}

TEST(LatencyHistogram, bucket_bounds_are_monotonic_and_contain_their_values) {
  for (std::uint64_t ns : {0ull, 1ull, 63ull, 64ull, 65ull, 127ull, 128ull, 1000ull, 123456ull, 10'000'000ull,
                           999'999'999'999ull}) {
    const std::size_t i = LatencyHistogram::index_of(ns);
    EXPECT_LE(LatencyHistogram::lower_bound(i), ns) << ns;
    if (i + 1 < LatencyHistogram::kBuckets) {
      EXPECT_GT(LatencyHistogram::lower_bound(i + 1), ns) << ns;
    }
  }
  for (std::size_t i = 1; i < LatencyHistogram::kBuckets; ++i)
    ASSERT_GT(LatencyHistogram::lower_bound(i), LatencyHistogram::lower_bound(i - 1));
}

TEST(LatencyHistogram, percentiles_of_a_uniform_ramp_within_bucket_error) {
  LatencyHistogram h;
  // 1..1000 us: p50 ~ 500 us, p99 ~ 990 us; buckets are <= 1/32 wide.
  for (int us = 1; us <= 1000; ++us) h.record(microseconds(us));
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_NEAR(to_seconds(h.percentile(0.50)) * 1e6, 500.0, 500.0 / 32 + 1);
  EXPECT_NEAR(to_seconds(h.percentile(0.99)) * 1e6, 990.0, 990.0 / 32 + 1);
  EXPECT_EQ(h.max(), microseconds(1000));
  h.reset();
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.percentile(0.5), Duration{0});
}

}  // namespace
}  // namespace followd::core
