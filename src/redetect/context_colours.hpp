// SPDX-License-Identifier: Apache-2.0
#pragma once
// Hard negatives for the colour check of rule 3: the colour signatures of
// the things in view most like the target while it was tracked confidently.
// At each observation the frame is tiled with patches of the target's size
// (one target width apart across, half a height down, none on the target);
// the `kCapacity` patches most alike to the target's colours so far are
// kept: another player in the same shirt, the person walking next to it, a
// background of the target's colour. A candidate whose clothes are no more
// like the target than like one of these cannot be told from a non-target
// seen before by its colour. Fixed capacity, no allocation.
#include <array>
#include <cstddef>

#include <opencv2/core.hpp>

#include "core/geometry.hpp"
#include "redetect/colour_signature.hpp"

namespace followd::redetect {

class ContextColours {
 public:
  static constexpr std::size_t kCapacity = 16;

  void clear() noexcept;
  /// Tiles `frame` around `target` (whose colours are `target_colour`) and
  /// keeps the patches most alike to it.
  void observe(const cv::Mat& frame, const core::Box& target, const ColourSignature& target_colour) noexcept;
  /// Highest colour similarity of `c` to any negative kept (0 when none).
  [[nodiscard]] double closest(const ColourSignature& c) const noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  /// The similarity to the target of the least alike negative kept.
  [[nodiscard]] double weakest_kept() const noexcept;

 private:
  struct Negative {
    ColourSignature colour;
    double likeness = 0.0;  ///< similarity to the target when seen
  };
  void keep(const ColourSignature& s, double likeness) noexcept;
  std::array<Negative, kCapacity> kept_{};
  std::size_t count_ = 0;
};

}  // namespace followd::redetect
