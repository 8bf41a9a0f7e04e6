// SPDX-License-Identifier: Apache-2.0
#include "redetect/target_memory.hpp"

#include <algorithm>

namespace followd::redetect {

void TargetMemory::clear() noexcept {
  next_ = count_ = newest_ = 0;
  kept_.reset();
  frame_ = 0;
  confident_run_ = 0;
  decline_start_ = -1;
  frozen_.reset();
  has_reference_ = false;
  ref_updates_ = 0;
  ref_peak_ = ref_psr_ = 0.0;
  aged_updates_ = 0;
  aged_peak_ = aged_psr_ = 0.0;
  frozen_colour_ = ColourSignature{};
  colour_updates_ = 0;
  colour_level_ = 0.0;
}

void TargetMemory::observe(const cv::Mat& frame, const core::Box& box, bool confident) {
  ++frame_;
  if (!confident) {
    if (decline_start_ < 0) decline_start_ = frame_;
    confident_run_ = 0;
    return;
  }
  decline_start_ = -1;
  // The first confident frame of a run is stored at once so that even a short
  // confident stretch leaves a memory; then one every `snapshot_every`.
  if (confident_run_++ % params_.snapshot_every != 0) return;
  if (kept_ && *kept_ == next_) next_ = (next_ + 1) % slots_.size();  // the kept one stays
  const ColourSignature colour = ColourSignature::of(frame, box);
  if (count_ > 0) {
    const auto& previous = slots_[newest_].colour;
    ++colour_updates_;
    const double rate = std::max(0.1, 1.0 / static_cast<double>(colour_updates_));
    colour_level_ += rate * (colour.similarity(previous) - colour_level_);
  }
  if (!has_reference_) {
    appearance_.store(Appearance::kReference, frame, box);
    has_reference_ = true;
  } else {
    const Probe p = appearance_.probe_snapshot(Appearance::kReference, frame, box.center(), box.h_px);
    ++ref_updates_;
    const double rate = std::max(0.1, 1.0 / static_cast<double>(ref_updates_));
    ref_peak_ += rate * (p.peak - ref_peak_);
    ref_psr_ += rate * (p.psr - ref_psr_);
  }
  if (count_ == slots_.size()) {
    // slots_[next_] is the oldest (but the kept one), about to be overwritten.
    const Probe p = appearance_.probe_snapshot(next_, frame, box.center(), box.h_px);
    ++aged_updates_;
    const double rate = std::max(0.1, 1.0 / static_cast<double>(aged_updates_));
    aged_peak_ += rate * (p.peak - aged_peak_);
    aged_psr_ += rate * (p.psr - aged_psr_);
  }
  appearance_.store(next_, frame, box);
  slots_[next_] = {box, frame_, colour};
  newest_ = next_;
  next_ = (next_ + 1) % slots_.size();
  if (count_ < slots_.size()) ++count_;
}

bool TargetMemory::freeze() {
  if (count_ == 0) return false;
  // Newest first: skip snapshots taken at or after the decline began, then
  // `freeze_lag` more (they were trained while the drift was building up).
  // By frame, not by ring position: the kept slot breaks the ring's order.
  // Slots 0..count_-1 are the written ones (the ring fills from 0).
  const std::int64_t limit = decline_start_ < 0 ? frame_ + 1 : decline_start_;
  // The (freeze_lag + 1)-th newest snapshot taken before `limit`, found by
  // stepping down through the frames (at most kSlots slots: a scan per step
  // is cheaper than a sort, and GCC 12 under -O2 with sanitizers reports a
  // false array-bounds error inside std::sort's insertion sort on this array).
  std::optional<std::size_t> chosen;
  std::int64_t below = limit;
  for (std::int64_t step = 0; step <= params_.freeze_lag; ++step) {
    chosen.reset();
    for (std::size_t i = 0; i < count_; ++i) {
      if (slots_[i].frame < below && (!chosen || slots_[i].frame > slots_[*chosen].frame)) chosen = i;
    }
    if (!chosen) break;
    below = slots_[*chosen].frame;
  }
  if (!chosen) {
    // Fewer snapshots than the lag asks for: the oldest one is the safest.
    std::size_t oldest = 0;
    for (std::size_t i = 1; i < count_; ++i) {
      if (slots_[i].frame < slots_[oldest].frame) oldest = i;
    }
    chosen = oldest;
  }
  freeze_slot(*chosen);
  return true;
}

void TargetMemory::confirm() noexcept {
  if (count_ > 0) kept_ = newest_;
}

bool TargetMemory::freeze_confirmed() {
  if (!kept_) return freeze();
  freeze_slot(*kept_);
  return true;
}

void TargetMemory::freeze_slot(std::size_t slot) {
  appearance_.freeze(slot);
  frozen_ = slots_[slot].box;
  frozen_colour_ = slots_[slot].colour;
}

std::optional<core::Box> TargetMemory::frozen_box() const noexcept { return frozen_; }

}  // namespace followd::redetect
