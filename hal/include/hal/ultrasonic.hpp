// SPDX-License-Identifier: Apache-2.0
#pragma once
// HC-SR04 maths, free of GPIO so it is tested on its own and shared by the
// libgpiod backend and the simulated sensors. The sensor answers a 10 us
// trigger with an ECHO pulse as long as the sound's round trip; with nothing
// in range it holds ECHO high for about 38 ms. No ECHO pulse at all means the
// sensor is silent (unpowered, unplugged, broken).
#include <algorithm>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "core/message.hpp"
#include "core/time.hpp"
#include "hal/params.hpp"
#include "hal/status.hpp"

namespace followd::hal {

/// Speed of sound in dry air at `temperature_c` (331.3 + 0.606 T m/s).
[[nodiscard]] constexpr double speed_of_sound_m_s(double temperature_c) noexcept {
  return 331.3 + 0.606 * temperature_c;
}

/// One-way distance of an echo pulse: the pulse spans the round trip.
[[nodiscard]] constexpr double echo_pulse_to_range_m(core::Duration pulse, double temperature_c) noexcept {
  return 0.5 * core::to_seconds(pulse) * speed_of_sound_m_s(temperature_c);
}

enum class PingKind : std::uint8_t {
  kRange,   ///< an echo inside [min_range_m, max_range_m]
  kNoEcho,  ///< pulse reached the no-echo time-out or lies outside the range limits
  kSilent,  ///< no ECHO pulse started, or it never ended
};

struct Ping {
  PingKind kind = PingKind::kSilent;
  double range_m = 0.0;  ///< meaningful for kRange
};

/// Classifies one ping from its edge stamps (nullopt: the edge never came
/// within the wait). A pulse as long as the no-echo time-out is "nothing in
/// range", not a distance.
[[nodiscard]] inline Ping classify_ping(std::optional<core::Timestamp> rise,
                                        std::optional<core::Timestamp> fall, const RangeParams& p) noexcept {
  if (!rise || !fall || *fall < *rise) return {PingKind::kSilent, 0.0};
  const core::Duration pulse = *fall - *rise;
  if (pulse >= std::chrono::milliseconds(p.no_echo_timeout_ms)) return {PingKind::kNoEcho, 0.0};
  const double r = echo_pulse_to_range_m(pulse, p.temperature_c);
  if (r < p.min_range_m || r > p.max_range_m) return {PingKind::kNoEcho, 0.0};
  return {PingKind::kRange, r};
}

/// Collects the ECHO edges of one ping from the event stream: the first
/// rising edge at or after the trigger, then the first falling edge after
/// it. Stray edges (a falling edge left from the previous ping, edges before
/// the trigger) are ignored.
class EchoEdges {
 public:
  explicit EchoEdges(core::Timestamp trigger) : trigger_(trigger) {}
  void on_edge(bool rising, core::Timestamp t) noexcept {
    if (t < trigger_ || fell_) return;
    if (rising && !rose_) {
      rise_ = t;
      rose_ = true;
    } else if (!rising && rose_ && t >= rise_) {
      fall_ = t;
      fell_ = true;
    }
  }
  [[nodiscard]] bool complete() const noexcept { return fell_; }
  [[nodiscard]] bool rose() const noexcept { return rose_; }
  [[nodiscard]] Ping classify(const RangeParams& p) const noexcept {
    // Flags instead of std::optional members: GCC 12 warns (falsely) about
    // maybe-uninitialised optionals here under -O3.
    return classify_ping(rose_ ? std::optional(rise_) : std::nullopt,
                         fell_ ? std::optional(fall_) : std::nullopt, p);
  }

 private:
  core::Timestamp trigger_;
  core::Timestamp rise_{};
  core::Timestamp fall_{};
  bool rose_ = false;
  bool fell_ = false;
};

/// Joins the pings of one measurement. `scratch` holds at least pings.size()
/// doubles (no allocation here: this runs on fl-range). The result is valid
/// when more than half of the pings saw a range; its range is their median
/// (the lower middle one for an even count). All pings silent: kUnavailable.
[[nodiscard]] inline Status combine_pings(std::span<const Ping> pings, std::span<double> scratch,
                                          core::RangeReading& out) noexcept {
  std::size_t ranges = 0;
  std::size_t silent = 0;
  for (const Ping& ping : pings) {
    if (ping.kind == PingKind::kRange && ranges < scratch.size()) scratch[ranges++] = ping.range_m;
    if (ping.kind == PingKind::kSilent) ++silent;
  }
  out.valid = false;
  out.range_m = 0.0;
  if (pings.empty() || silent == pings.size()) return Status::kUnavailable;
  if (2 * ranges <= pings.size()) return Status::kOk;
  const auto mid = scratch.begin() + static_cast<std::ptrdiff_t>((ranges - 1) / 2);
  std::nth_element(scratch.begin(), mid, scratch.begin() + static_cast<std::ptrdiff_t>(ranges));
  out.range_m = *mid;
  out.valid = true;
  return Status::kOk;
}

/// The last `capacity` pings of one sensor. fl-range fires each sensor once
/// per round (RangeRoundRobin), so a reading is the median over the sensor's
/// last rounds: every reading is replaced each round and one outlier ping is
/// still rejected (a burst of `capacity` pings per reading would make the
/// round `capacity` times longer).
class PingWindow {
 public:
  /// Allocates: build it in configure(), not on fl-range.
  explicit PingWindow(std::size_t capacity)
      : pings_(std::max<std::size_t>(1, capacity)), scratch_(pings_.size()) {}
  void push(const Ping& ping) noexcept {
    pings_[next_] = ping;
    next_ = (next_ + 1) % pings_.size();
    count_ = std::min(count_ + 1, pings_.size());
  }
  void clear() noexcept { next_ = count_ = 0; }
  [[nodiscard]] std::size_t count() const noexcept { return count_; }
  /// combine_pings over the pings held (fewer than capacity after a clear()).
  [[nodiscard]] Status combine(core::RangeReading& out) noexcept {
    return combine_pings(std::span<const Ping>(pings_.data(), count_), scratch_, out);
  }

 private:
  std::vector<Ping> pings_;
  std::vector<double> scratch_;
  std::size_t next_ = 0;
  std::size_t count_ = 0;
};

/// HC-SR04: ECHO rises about 0.5 ms after the 10 us trigger (the 40 kHz
/// burst goes out first); counted as 1 ms in the schedule's arithmetic.
inline constexpr double kTriggerToEchoS = 1e-3;

/// fl-range's schedule in numbers: one ping per cycle, the sensors in turn
/// (RangeRoundRobin). A reading is stamped with its ping's trigger time and
/// published when the ping ends, so the oldest reading the servo can hold
/// is one refresh interval plus the ping that replaces it.
struct RangeTiming {
  double ping_s = 0.0;       ///< trigger to the end of a no-echo pulse (the longest a working sensor takes)
  double slot_s = 0.0;       ///< one cycle: max(loop period, ping + inter_ping_gap_ms)
  double refresh_s = 0.0;    ///< between two readings of one sensor: sensors x slot
  double worst_age_s = 0.0;  ///< age of a reading just before the next replaces it: refresh + ping
};

[[nodiscard]] inline RangeTiming range_timing(const RangeParams& p, double loop_period_s) noexcept {
  RangeTiming t;
  t.ping_s = kTriggerToEchoS + 1e-3 * p.no_echo_timeout_ms;
  t.slot_s = std::max(loop_period_s, t.ping_s + 1e-3 * p.inter_ping_gap_ms);
  t.refresh_s = static_cast<double>(std::max<std::size_t>(1, p.sensors.size())) * t.slot_s;
  t.worst_age_s = t.refresh_s + t.ping_s;
  return t;
}

}  // namespace followd::hal
