// SPDX-License-Identifier: Apache-2.0
#pragma once
// What the re-detector needs from the tracker's correlation filter: store
// snapshots of the model, evaluate a frozen snapshot at a candidate (the
// response y_j of paper eq. 20-21 and the peak offset of eq. 26-27), and hand
// tracking back with the frozen model. KcfAppearance implements it over
// track::KcfTracker; tests use an image-template fake.
#include <cstddef>

#include <opencv2/core.hpp>

#include "core/geometry.hpp"

namespace followd::redetect {

struct Probe {
  double peak = 0.0;         ///< maximum of the response y_j (y*_j)
  double psr = 0.0;          ///< peak-to-sidelobe ratio of that response
  core::Point2 offset_px{};  ///< peak position minus the sample centre, image px
};

class Appearance {
 public:
  static constexpr std::size_t kSlots = 8;  ///< snapshot ring size
  /// One more slot, outside the ring: the target's reference, the first
  /// confident snapshot after a start (the user's or the detector's choice).
  static constexpr std::size_t kReference = kSlots;
  virtual ~Appearance() = default;
  /// Copies the tracker's current model (just trained on `frame` at `box`)
  /// into `slot` <= kReference.
  virtual void store(std::size_t slot, const cv::Mat& frame, const core::Box& box) = 0;
  /// Makes snapshot `slot` the frozen memory used by probe() and resume().
  virtual void freeze(std::size_t slot) = 0;
  /// Response of the frozen memory to a sample centred on `center`, with the
  /// memorised sampling window scaled to a target `target_h_px` tall.
  [[nodiscard]] virtual Probe probe(const cv::Mat& frame, core::Point2 center, double target_h_px) const = 0;
  /// The same for snapshot `slot` (<= kReference) instead of the frozen one.
  [[nodiscard]] virtual Probe probe_snapshot(std::size_t slot, const cv::Mat& frame, core::Point2 center,
                                             double target_h_px) const = 0;
  /// Restarts the tracker on `box` with its model restored from the memory.
  virtual bool resume(const cv::Mat& frame, const core::Box& box) = 0;
  /// After resume(): trains the tracker's model on `box` as on a first frame
  /// (the memory answered the target there weakly: a new pose). Default:
  /// nothing to learn.
  virtual bool relearn(const cv::Mat& /*frame*/, const core::Box& /*box*/) { return true; }
};

}  // namespace followd::redetect
