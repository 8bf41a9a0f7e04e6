// SPDX-License-Identifier: Apache-2.0
#pragma once
// The target's memory (method.md 2.1): a ring of model snapshots taken on
// confident frames only. When the target is lost, the snapshot frozen is one
// from before the confidence started to drop (and `freeze_lag` snapshots
// older than the newest such one), so the drift of the last frames before the
// loss never enters the memory. The first confident snapshot is also kept
// apart as the reference, and its answer to the target at every later
// snapshot is averaged (the level a re-found target should reach under it).
// Real-time safe apart from what Appearance::store does.
#include <array>
#include <cstdint>
#include <optional>

#include "core/geometry.hpp"
#include "redetect/appearance.hpp"
#include "redetect/colour_signature.hpp"
#include "redetect/params.hpp"

namespace followd::redetect {

class TargetMemory {
 public:
  TargetMemory(const MemoryParams& params, Appearance& appearance)
      : params_(params), appearance_(appearance) {}

  /// Forgets every snapshot (a new target).
  void clear() noexcept;
  /// Call on every tracked frame; `confident` from the LossDetector.
  void observe(const cv::Mat& frame, const core::Box& box, bool confident);
  /// Freezes the memory; false when no confident snapshot exists.
  bool freeze();
  /// The people detector found the person on the box of the latest observe():
  /// the newest snapshot (taken at or before it) is kept until the next
  /// confirmation, whatever the ring overwrites meanwhile.
  void confirm() noexcept;
  /// Freezes the snapshot kept by the last confirm() (the box was on the
  /// person then); without one, as freeze().
  bool freeze_confirmed();
  /// Box (size) of the target when the frozen snapshot was taken.
  [[nodiscard]] std::optional<core::Box> frozen_box() const noexcept;
  [[nodiscard]] std::size_t snapshots() const noexcept { return count_; }
  /// The ring slot written last (valid when snapshots() > 0).
  [[nodiscard]] std::size_t newest_slot() const noexcept { return newest_; }
  /// The reference snapshot (first confident frame after clear) exists.
  [[nodiscard]] bool has_reference() const noexcept { return has_reference_; }
  /// Running mean of the reference's peak and PSR on the tracked target at
  /// later snapshots: how the reference answers the target as it changes.
  [[nodiscard]] double reference_peak_level() const noexcept { return ref_peak_; }
  [[nodiscard]] double reference_psr_level() const noexcept { return ref_psr_; }
  /// Running mean of the oldest ring snapshot's peak and PSR on the tracked
  /// target at each later snapshot once the ring is full: how a memory about
  /// a ring's span old (kSlots x snapshot_every confident frames) answers the
  /// true target, the age a re-found target has under the frozen memory.
  /// 0 until the ring is full.
  [[nodiscard]] double aged_peak_level() const noexcept { return aged_peak_; }
  [[nodiscard]] double aged_psr_level() const noexcept { return aged_psr_; }
  /// Colour signature of the target at the frozen snapshot (invalid before freeze()).
  [[nodiscard]] const ColourSignature& frozen_colour() const noexcept { return frozen_colour_; }
  /// Running mean of the colour similarity of the target at each snapshot to
  /// the snapshot before: how alike the tracked target stays to itself.
  [[nodiscard]] double colour_level() const noexcept { return colour_level_; }

 private:
  struct Slot {
    core::Box box{};
    std::int64_t frame = 0;
    ColourSignature colour;
  };
  /// Freezes `slot` as the memory.
  void freeze_slot(std::size_t slot);

  MemoryParams params_;
  Appearance& appearance_;
  std::array<Slot, Appearance::kSlots> slots_{};
  std::size_t next_ = 0;             ///< ring write position
  std::size_t newest_ = 0;           ///< the last slot written
  std::optional<std::size_t> kept_;  ///< slot kept by confirm(), out of the rotation
  std::size_t count_ = 0;            ///< valid snapshots
  std::int64_t frame_ = 0;
  std::int64_t confident_run_ = 0;
  std::int64_t decline_start_ = -1;  ///< first frame of the current non-confident run
  std::optional<core::Box> frozen_;
  bool has_reference_ = false;
  std::int64_t ref_updates_ = 0;
  double ref_peak_ = 0.0;
  double ref_psr_ = 0.0;
  std::int64_t aged_updates_ = 0;
  double aged_peak_ = 0.0;
  double aged_psr_ = 0.0;
  ColourSignature frozen_colour_;
  std::int64_t colour_updates_ = 0;
  double colour_level_ = 0.0;
};

}  // namespace followd::redetect
