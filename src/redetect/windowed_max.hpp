// SPDX-License-Identifier: Apache-2.0
#pragma once
// The highest value seen over the last `window_s` seconds, kept in a fixed
// number of time buckets (no allocation: usable on the tracking path). A
// value is forgotten between (kBuckets - 1) / kBuckets and 1 window after it
// was added. Window 0: nothing is ever forgotten (a plain running maximum).
#include <array>
#include <cmath>
#include <cstdint>

namespace followd::redetect {

class WindowedMax {
 public:
  static constexpr std::int64_t kBuckets = 8;

  explicit WindowedMax(double window_s = 0.0) noexcept { reset(window_s); }

  /// Forgets every value; `window_s` <= 0: never forget.
  void reset(double window_s) noexcept {
    width_s_ = window_s > 0.0 ? window_s / static_cast<double>(kBuckets) : 0.0;
    buckets_.fill({});
  }
  void add(double t_s, double value) noexcept {
    const std::int64_t id = bucket_of(t_s);
    Bucket& b = buckets_[slot_of(id)];
    if (!b.used || b.id != id) b = {id, value, true};
    if (value > b.max) b.max = value;
  }
  /// The highest value added within the window before `t_s` (0: none).
  [[nodiscard]] double max(double t_s) const noexcept {
    const std::int64_t now = bucket_of(t_s);
    double m = 0.0;
    for (const Bucket& b : buckets_) {
      if (b.used && b.id > now - kBuckets && b.id <= now && b.max > m) m = b.max;
    }
    return m;
  }

 private:
  struct Bucket {
    std::int64_t id = 0;
    double max = 0.0;
    bool used = false;
  };
  [[nodiscard]] std::int64_t bucket_of(double t_s) const noexcept {
    return width_s_ > 0.0 && std::isfinite(t_s) ? static_cast<std::int64_t>(std::floor(t_s / width_s_)) : 0;
  }
  [[nodiscard]] static std::size_t slot_of(std::int64_t id) noexcept {
    return static_cast<std::size_t>(((id % kBuckets) + kBuckets) % kBuckets);
  }
  double width_s_ = 0.0;
  std::array<Bucket, kBuckets> buckets_{};
};

}  // namespace followd::redetect
