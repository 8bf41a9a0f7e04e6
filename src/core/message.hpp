// SPDX-License-Identifier: Apache-2.0
#pragma once
// Messages between pipeline stages. Every one carries the monotonic time its
// data was sampled (not when it was processed) and the sequence number of the
// sample it derives from, so a stage can tell staleness and measure latency.
#include <cstdint>

#include "core/geometry.hpp"
#include "core/time.hpp"

namespace followd::core {

template <class T>
struct Sample {
  T value{};
  Timestamp stamp{};      ///< when the underlying data was captured
  std::uint64_t seq = 0;  ///< sequence number of the capture it derives from
};

/// What the vision worker knows about the target.
enum class TargetState : std::uint8_t {
  kNone,      ///< no target selected (idle)
  kTracking,  ///< box is a confident measurement of the target
  kLost,      ///< target not visible; box is the last confident one
};

/// Side of the image the target was last seen leaving towards.
enum class Side : std::int8_t { kUnknown = 0, kLeft = -1, kRight = 1 };

struct Measurement {
  TargetState state = TargetState::kNone;
  Box box{};                          ///< target box in image pixels (valid when tracking)
  double peak = 0.0;                  ///< correlation peak value, [0, 1] nominal
  double psr = 0.0;                   ///< peak-to-sidelobe ratio
  Side search_side = Side::kUnknown;  ///< where to look when lost
  Timestamp capture_stamp{};          ///< capture time of the frame measured
  std::uint64_t frame_seq = 0;
  /// Lost only: a re-detection candidate being confirmed (it passed the
  /// rules and waits for more passes), its centre in this frame's pixels,
  /// or with none the place the re-acquirer predicts the target at (in the
  /// image). The search turn keeps it in view instead of sweeping it out of
  /// the image; it is not the target yet, so nothing drives toward it.
  bool has_candidate = false;
  Point2 candidate{};
  /// The candidate is the re-acquirer's prediction (no detection there):
  /// the search may face it, the trail drive does not wait on it.
  bool candidate_is_aim = false;
};

struct RangeReading {
  double range_m = 0.0;
  bool valid = false;  ///< false: no echo, sensor silent or out of range
  Timestamp stamp{};
  std::uint8_t sensor = 0;  ///< index into the configured sensors
};

}  // namespace followd::core
