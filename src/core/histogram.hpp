// SPDX-License-Identifier: Apache-2.0
#pragma once
// Latency / jitter histogram: log-linear buckets (exact below 64 ns, then 32
// sub-buckets per power of two: <= 3.2 % relative error) from 0 to ~18 min.
// One writer (a real-time thread: record() is a relaxed atomic increment, no
// allocation), any number of readers (status, benchmark) reading an
// approximate snapshot:
//
//   core::LatencyHistogram h;
//   h.record(now - capture_stamp);      // fl-servo
//   h.percentile(0.99);                 // status thread, as a Duration
#include <array>
#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>

#include "core/time.hpp"

namespace followd::core {

class LatencyHistogram {
 public:
  static constexpr int kSubBits = 5;                       // 32 sub-buckets per octave
  static constexpr std::uint64_t kExact = 2u << kSubBits;  // 64: values below are exact
  static constexpr int kMaxBit = 40;                       // 2^40 ns ~ 18 min
  static constexpr std::size_t kBuckets =
      kExact + static_cast<std::size_t>(kMaxBit - kSubBits) * (1u << kSubBits);

  /// Records one sample; negative durations count as 0, huge ones saturate.
  void record(Duration d) noexcept {
    const auto ns = d.count() < 0 ? std::uint64_t{0} : static_cast<std::uint64_t>(d.count());
    buckets_[index_of(ns)].fetch_add(1, std::memory_order_relaxed);
    count_.fetch_add(1, std::memory_order_relaxed);
    std::uint64_t seen = max_.load(std::memory_order_relaxed);
    while (ns > seen && !max_.compare_exchange_weak(seen, ns, std::memory_order_relaxed)) {
    }
  }

  [[nodiscard]] std::uint64_t count() const noexcept { return count_.load(std::memory_order_relaxed); }
  [[nodiscard]] Duration max() const noexcept {
    return Duration{static_cast<std::int64_t>(max_.load(std::memory_order_relaxed))};
  }

  /// The q-quantile (0..1) as the midpoint of the bucket holding it; 0 when empty.
  [[nodiscard]] Duration percentile(double q) const noexcept {
    std::uint64_t total = 0;
    for (const auto& b : buckets_) total += b.load(std::memory_order_relaxed);
    if (total == 0) return Duration{0};
    const double clamped = q < 0.0 ? 0.0 : (q > 1.0 ? 1.0 : q);
    auto rank = static_cast<std::uint64_t>(clamped * static_cast<double>(total - 1)) + 1;
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < kBuckets; ++i) {
      seen += buckets_[i].load(std::memory_order_relaxed);
      if (seen >= rank) {
        const std::uint64_t lo = lower_bound(i);
        const std::uint64_t hi = i + 1 < kBuckets ? lower_bound(i + 1) : lo + 1;
        return Duration{static_cast<std::int64_t>(lo + (hi - lo) / 2)};
      }
    }
    return max();
  }

  void reset() noexcept {
    for (auto& b : buckets_) b.store(0, std::memory_order_relaxed);
    count_.store(0, std::memory_order_relaxed);
    max_.store(0, std::memory_order_relaxed);
  }

  /// Bucket arithmetic, public for tests.
  [[nodiscard]] static constexpr std::size_t index_of(std::uint64_t ns) noexcept {
    if (ns < kExact) return static_cast<std::size_t>(ns);
    const int msb = 63 - std::countl_zero(ns);  // >= kSubBits + 1
    if (msb >= kMaxBit) return kBuckets - 1;
    const int shift = msb - kSubBits;
    const std::uint64_t sub = (ns >> shift) - (std::uint64_t{1} << kSubBits);
    return static_cast<std::size_t>(kExact) +
           static_cast<std::size_t>(msb - kSubBits - 1) * (std::size_t{1} << kSubBits) +
           static_cast<std::size_t>(sub);
  }
  [[nodiscard]] static constexpr std::uint64_t lower_bound(std::size_t index) noexcept {
    if (index < kExact) return index;
    const std::size_t rel = index - static_cast<std::size_t>(kExact);
    const int octave = static_cast<int>(rel >> kSubBits);  // 0 -> msb = kSubBits + 1
    const std::uint64_t sub = rel & ((std::size_t{1} << kSubBits) - 1);
    const int shift = octave + 1;
    return ((std::uint64_t{1} << kSubBits) + sub) << shift;
  }

 private:
  std::array<std::atomic<std::uint64_t>, kBuckets> buckets_{};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::uint64_t> max_{0};
};

}  // namespace followd::core
