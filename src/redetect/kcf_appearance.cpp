// SPDX-License-Identifier: Apache-2.0
#include "redetect/kcf_appearance.hpp"

namespace followd::redetect {

void KcfAppearance::store(std::size_t slot, const cv::Mat&, const core::Box&) {
  if (slot < slots_.size()) slots_[slot] = tracker_.model();
}

void KcfAppearance::freeze(std::size_t slot) {
  if (slot < slots_.size()) frozen_ = slot;
}

Probe KcfAppearance::probe(const cv::Mat& frame, core::Point2 center, double target_h_px) const {
  return probe_snapshot(frozen_, frame, center, target_h_px);
}

Probe KcfAppearance::probe_snapshot(std::size_t slot, const cv::Mat& frame, core::Point2 center,
                                    double target_h_px) const {
  if (slot >= slots_.size()) return {};
  const auto p = tracker_.probe(slots_[slot], frame, center, target_h_px);
  return {p.peak, p.psr, p.offset_px};
}

bool KcfAppearance::resume(const cv::Mat& frame, const core::Box& box) {
  return tracker_.resume(frame, box, slots_[frozen_]);
}

bool KcfAppearance::relearn(const cv::Mat& frame, const core::Box& box) {
  return tracker_.rescale(frame, box);
}

}  // namespace followd::redetect
