// SPDX-License-Identifier: Apache-2.0
#include "redetect/presence_check.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace followd::redetect {

PresenceCheck::PresenceCheck(const LossParams& params, Detector& detector)
    : params_(params), detector_(detector) {
  found_.reserve(64);
}

void PresenceCheck::reset() noexcept {
  restart();
  armed_ = false;
}

void PresenceCheck::restart() noexcept {
  misses_ = 0;
  started_ = false;
}

cv::Rect PresenceCheck::region(const core::Box& box, cv::Size frame) const noexcept {
  // HOG's window holds the person with a margin (about 1.25x its height), so
  // the region must reach beyond the box for a person of the box's size to
  // fit a window at all.
  const double m = params_.presence_margin * box.h_px;
  const cv::Rect grown(
      cv::Point(static_cast<int>(std::floor(box.x_px - m)), static_cast<int>(std::floor(box.y_px - m))),
      cv::Point(static_cast<int>(std::ceil(box.right_px() + m)),
                static_cast<int>(std::ceil(box.bottom_px() + m))));
  return grown & cv::Rect(0, 0, frame.width, frame.height);
}

bool PresenceCheck::covers(const core::Box& box, const std::vector<Detection>& people) const noexcept {
  for (const auto& d : people) {
    const core::Box overlap = core::intersection(box, d.box);
    if (!overlap.valid()) continue;
    // Of the smaller box: a tight person inside a loose track box counts, and
    // so does a track box on a part of the person (head, torso).
    const double smaller = std::min(box.area_px2(), d.box.area_px2());
    if (overlap.area_px2() >= params_.presence_overlap * smaller) return true;
  }
  return false;
}

PresenceVerdict PresenceCheck::update(const cv::Mat& frame, const core::Box& box, double now_s) {
  PresenceVerdict v;
  if (!started_) {
    started_ = true;
    next_check_s_ = now_s + params_.presence_period_s;
  }
  if (!enabled() || !box.valid() || now_s < next_check_s_) return v;
  // The next check one period after this one; a stalled clock (a frame late
  // by seconds) does not make up for the checks it skipped.
  next_check_s_ += params_.presence_period_s;
  if (next_check_s_ <= now_s) next_check_s_ = now_s + params_.presence_period_s;
  const auto t0 = std::chrono::steady_clock::now();
  detector_.detect(frame, {region(box, frame.size()), box.h_px}, found_);
  last_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  v.checked = true;
  v.person = covers(box, found_);
  armed_ = armed_ || v.person;
  misses_ = v.person ? 0 : misses_ + 1;
  v.absent = armed_ && misses_ >= params_.presence_misses;
  return v;
}

}  // namespace followd::redetect
