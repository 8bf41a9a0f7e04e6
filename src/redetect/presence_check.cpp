// SPDX-License-Identifier: Apache-2.0
#include "redetect/presence_check.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "redetect/loss_detector.hpp"
#include "redetect/redetector.hpp"

namespace followd::redetect {

namespace {
/// The least margin: the detector's window (about 1.33 person heights tall,
/// 0.67 wide) still fits around a person of the box's height.
constexpr double kLeastMarginHeights = 0.2;

/// The pyramid of a check is centred on a person at most this far below
/// (or 1 / this above) the box's height, whatever the last hit found.
constexpr double kLeastPersonRatio = 0.5;

/// Region area in box heights squared: the detector magnifies the region to
/// the box's height, so its time per such unit is about constant.
double area_units(const cv::Rect& roi, double h_px) noexcept {
  return static_cast<double>(roi.area()) / std::max(1.0, h_px * h_px);
}
}  // namespace

std::int64_t misses_needed(const LossParams& p, std::int64_t hits, std::int64_t checks_to_last_hit,
                           std::int64_t floor) noexcept {
  if (hits <= 0 || checks_to_last_hit <= 0) return p.presence_max_misses;
  const double rate = std::min(1.0, static_cast<double>(hits) / static_cast<double>(checks_to_last_hit));
  if (rate >= 1.0) return floor;
  // (1 - rate)^n <= false_loss
  const double n = std::ceil(std::log(p.presence_false_loss) / std::log(1.0 - rate));
  if (!(n < static_cast<double>(p.presence_max_misses))) return p.presence_max_misses;
  return std::max(floor, static_cast<std::int64_t>(n));
}

PresenceCheck::PresenceCheck(const LossParams& params, Detector& detector, const hal::Clock& clock)
    : params_(params), detector_(detector), clock_(clock) {
  found_.reserve(64);
}

void PresenceCheck::reset() noexcept {
  restart();
  armed_ = false;
  checks_ = hits_ = checks_to_last_hit_ = skipped_ = 0;
}

std::int64_t PresenceCheck::misses_needed() const noexcept {
  return redetect::misses_needed(params_, hits_, checks_to_last_hit_,
                                 stalled_ ? params_.stall_misses : params_.presence_misses);
}

bool PresenceCheck::still_since_start(const core::Box& box, const EgoMotion& ego) const noexcept {
  const StillSpan& s = *still_;
  const double tolerance = params_.stall_shift_heights * s.box.h_px;
  // In the scene: a still thing moves in the image by the heading's shift.
  const double scene_dx = (box.center().x_px - ego.heading_px) - (s.box.center().x_px - s.ego.heading_px);
  const double dy = box.center().y_px - s.box.center().y_px;
  return std::abs(scene_dx) <= tolerance && std::abs(dy) <= tolerance &&
         std::abs(box.h_px / s.box.h_px - 1.0) <= params_.stall_shift_heights &&
         std::abs(ego.travel_m - s.ego.travel_m) <= params_.stall_travel_m;
}

void PresenceCheck::follow_stillness(const core::Box& box, cv::Size frame, double now_s,
                                     const std::optional<EgoMotion>& ego) noexcept {
  if (!ego || params_.stall_s <= 0.0 || !box.valid()) {
    still_.reset();
  } else if (!still_ || !still_since_start(box, *ego)) {
    still_ = StillSpan{box, *ego, now_s};  // moved: a new span starts here
  }
  // Only a box whole inside the image: the detector misses a person cut
  // off by the edge (the feet of a person close to the robot), so its
  // misses say little.
  stalled_ = still_ && now_s - still_->off_person_s >= params_.stall_s && inside_fraction(box, frame) > 0.999;
}

double PresenceCheck::hit_rate() const noexcept {
  return checks_to_last_hit_ > 0 ? static_cast<double>(hits_) / static_cast<double>(checks_to_last_hit_)
                                 : 0.0;
}

bool PresenceCheck::slid_off(const core::Box& box, const std::optional<EgoMotion>& ego) const noexcept {
  if (!last_hit_ || !(params_.slid_off_widths > 0.0)) return false;
  // Where the hit found her, now: a still person moves in the image by the
  // heading's change.
  const double turn_px = ego && last_hit_->heading_px ? ego->heading_px - *last_hit_->heading_px : 0.0;
  const core::Box there{last_hit_->person.x_px + turn_px, last_hit_->person.y_px, last_hit_->person.w_px,
                        last_hit_->person.h_px};
  // The same person at the same place: a detection on her box then by the
  // IoU detection benchmarks count as the same object (a partial detection
  // inside it, as presence_overlap's share of the smaller box would take, is
  // not: OTB Woman, a box 0.37 heights lower, inside hers then).
  constexpr double kSamePlaceIou = 0.5;
  const Detection* her = nullptr;
  double her_iou = kSamePlaceIou;
  for (const auto& d : found_) {
    if (const double iou = core::iou(d.box, there); iou >= her_iou) {
      her = &d;
      her_iou = iou;
    }
  }
  if (her == nullptr) return false;
  // Her offset from the box then and now: the box's own motion away from her.
  const core::Point2 then{last_hit_->person.center().x_px - last_hit_->box.center().x_px,
                          last_hit_->person.center().y_px - last_hit_->box.center().y_px};
  const core::Point2 now{her->box.center().x_px - box.center().x_px,
                         her->box.center().y_px - box.center().y_px};
  return std::hypot(now.x_px - then.x_px, now.y_px - then.y_px) > params_.slid_off_widths * box.w_px;
}

void PresenceCheck::restart() noexcept {
  misses_ = 0;
  last_hit_.reset();
  schedule_.reset();
  still_.reset();
  stalled_ = false;
  anchor_run_ = 0;
  anchor_sum_ = 0.0;
  growth_owed_ = false;
  person_ratio_ = 1.0;
}

double PresenceCheck::expected_person_h(const core::Box& box) const noexcept {
  return person_ratio_ * box.h_px;
}

cv::Rect PresenceCheck::region(const core::Box& box, cv::Size frame, double margin_heights) const noexcept {
  // HOG's window holds the person with a margin (about 1.33x its height), so
  // the region must reach beyond the box for a person of the box's size to
  // fit a window at all.
  const double m = (margin_heights < 0.0 ? params_.presence_margin : margin_heights) * box.h_px;
  const cv::Rect grown(
      cv::Point(static_cast<int>(std::floor(box.x_px - m)), static_cast<int>(std::floor(box.y_px - m))),
      cv::Point(static_cast<int>(std::ceil(box.right_px() + m)),
                static_cast<int>(std::ceil(box.bottom_px() + m))));
  const cv::Rect image(0, 0, frame.width, frame.height);
  // Padded only where the box still overlaps the image: a box wholly
  // outside has nothing to look at.
  if (params_.presence_pad && (grown & image).area() > 0) return grown;
  return grown & image;
}

const Detection* PresenceCheck::person_on(const core::Box& box,
                                          const std::vector<Detection>& people) const noexcept {
  const Detection* best = nullptr;
  double best_share = 0.0;
  for (const auto& d : people) {
    const core::Box overlap = core::intersection(box, d.box);
    if (!overlap.valid()) continue;
    // Of the smaller box: a tight person inside a loose track box counts, and
    // so does a track box on a part of the person (head, torso).
    const double share = overlap.area_px2() / std::min(box.area_px2(), d.box.area_px2());
    if (share >= params_.presence_overlap && share > best_share) {
      best = &d;
      best_share = share;
    }
  }
  return best;
}

bool PresenceCheck::covers(const core::Box& box, const std::vector<Detection>& people) const noexcept {
  return person_on(box, people) != nullptr;
}

double PresenceCheck::anchor_on_hit(double ratio) noexcept {
  if (params_.anchor_hits <= 0) return 0.0;
  // After a growth cut to anchor_max_growth, hits that still find the person
  // taller than the box by anchor_continue_margin continue it (square: the
  // box grown 1.1x of its 0.8x stayed 0.85-0.9x, every later hit 1.13-1.18x,
  // inside anchor_margin); the first hit that fits the box ends that.
  // A shorter reading has its own margin: HOG reads a person too tall, not
  // too short, and a box too large is the side that does not mend itself.
  const bool continuing = growth_owed_ && ratio > 1.0;
  const double margin = ratio < 1.0  ? params_.anchor_shrink_margin
                        : continuing ? params_.anchor_continue_margin
                                     : params_.anchor_margin;
  const bool other_height = std::abs(ratio - 1.0) > margin;
  const double mean = anchor_run_ > 0 ? anchor_sum_ / static_cast<double>(anchor_run_) : ratio;
  const bool agrees = std::abs(ratio - mean) <= params_.anchor_agree * mean;
  if (!other_height) {
    anchor_run_ = 0;
    anchor_sum_ = 0.0;
    growth_owed_ = false;
    return 0.0;
  }
  if (!agrees) {  // a new run starts with this hit
    anchor_run_ = 0;
    anchor_sum_ = 0.0;
  }
  ++anchor_run_;
  anchor_sum_ += ratio;
  if (anchor_run_ < params_.anchor_hits) return 0.0;
  const double anchor = anchor_sum_ / static_cast<double>(anchor_run_);
  anchor_run_ = 0;
  anchor_sum_ = 0.0;
  // A box too large holds the person's background, which then answers the
  // scale filter and keeps it large; a box too small still holds the
  // person: the growth is cut, a shrink is not. (HOG measures a near person
  // on the padded region 1.0-1.25x too tall: corner, 10.3-10.8 s, a 393 px
  // figure as 460-493 px; the whole step put the box on the background.)
  growth_owed_ = anchor > params_.anchor_max_growth;
  return std::min(anchor, params_.anchor_max_growth);
}

double PresenceCheck::expected_ms(const cv::Rect& roi, double h_px) const {
  if (cost_model_ != nullptr) return cost_model_->detect_ms({roi, h_px});
  return (ms_per_unit_ + 2.0 * ms_per_unit_dev_) * area_units(roi, h_px);
}

cv::Rect PresenceCheck::budgeted_region(const core::Box& box, cv::Size frame) const {
  // Shrink the margin until the expected time fits; unknown (the first
  // check without a cost model) is taken as fitting, and measured.
  for (double m = params_.presence_margin;; m = std::max(kLeastMarginHeights, 0.8 * m)) {
    const cv::Rect r = region(box, frame, m);
    if (expected_ms(r, expected_person_h(box)) <= params_.presence_budget_ms) return r;
    if (m <= kLeastMarginHeights) return {};
  }
}

PresenceVerdict PresenceCheck::update(const cv::Mat& frame, const core::Box& box, double now_s,
                                      std::optional<EgoMotion> ego) {
  PresenceVerdict v;
  if (!enabled()) return v;
  follow_stillness(box, frame.size(), now_s, ego);
  const core::Timestamp now = core::Timestamp{core::from_seconds(now_s)};
  if (!schedule_) schedule_.emplace(core::from_seconds(params_.presence_period_s), now);
  if (!box.valid() || now < schedule_->deadline()) return v;
  // The next check one period after this one; a stalled clock (a frame late
  // by seconds) does not make up for the checks it skipped.
  (void)schedule_->wake(now);
  const cv::Rect roi = budgeted_region(box, frame.size());
  if (roi.empty()) {
    ++skipped_;
    v.skipped = true;
    // A measured figure can be one slow call's (the machine was busy):
    // lower it a little on each skip so a later check is tried and measured.
    ms_per_unit_ *= kSkippedCallDecay;
    ms_per_unit_dev_ *= kSkippedCallDecay;
    return v;
  }
  const double person_h = expected_person_h(box);
  const core::Timestamp t0 = clock_.now();
  detector_.detect(frame, {roi, person_h}, found_);
  last_ms_ = std::chrono::duration<double, std::milli>(clock_.now() - t0).count();
  if (cost_model_ == nullptr) {
    const double per_unit = last_ms_ / std::max(1e-9, area_units(roi, person_h));
    if (ms_per_unit_ <= 0.0) {
      ms_per_unit_ = per_unit;
    } else {
      constexpr double kRate = 0.2;
      ms_per_unit_dev_ += kRate * (std::abs(per_unit - ms_per_unit_) - ms_per_unit_dev_);
      ms_per_unit_ += kRate * (per_unit - ms_per_unit_);
    }
  }
  v.checked = true;
  const Detection* person = person_on(box, found_);
  v.person = person != nullptr;
  ++checks_;
  if (person != nullptr) {
    ++hits_;
    checks_to_last_hit_ = checks_;
    v.person_h_px = person->box.h_px;
    v.person_box = person->box;
    // The person in the detection: HOG's box reaches above the head by its
    // bias, the feet stand on its bottom (bias 1: the detection's own centre).
    // Only a hit finding the person shorter than the box is read so, unless
    // anchor_bias_taller: a box too large is the side that does not mend
    // itself, while a box too small only just reaches the growth margin on
    // the raw reading (square seed 1: the box 0.82-0.88x the figure, HOG
    // 1.13-1.20x the box; corrected, its one growth at 12.3 s never came).
    const double corrected_h_px = person->box.h_px / params_.anchor_detection_bias;
    const double person_h_px =
        corrected_h_px < box.h_px || params_.anchor_bias_taller ? corrected_h_px : person->box.h_px;
    const core::Point2 person_center{person->box.center().x_px,
                                     person->box.y_px + (person->box.h_px - person_h_px) + 0.5 * person_h_px};
    if (const double ratio = anchor_on_hit(person_h_px / box.h_px); ratio > 0.0)
      v.anchor = core::Box::from_center(person_center, ratio * box.w_px, ratio * box.h_px);
    // The next check's pyramid is centred on the height found (relative to
    // the box it will see: the resized one after an anchor).
    const double next_box_h = v.anchor ? v.anchor->h_px : box.h_px;
    person_ratio_ = std::clamp(v.person_h_px / next_box_h, kLeastPersonRatio, 1.0 / kLeastPersonRatio);
  } else {
    person_ratio_ = 1.0;  // a miss may be the pyramid's: look at the box's height again
  }
  armed_ = armed_ || v.person;
  v.slid_off = !v.person && slid_off(box, ego);
  last_hit_.reset();
  if (person != nullptr)
    last_hit_ = Hit{person->box, box, ego ? std::optional<double>(ego->heading_px) : std::nullopt};
  misses_ = v.person ? 0 : misses_ + 1;
  // A hit: the box is on a person now, still or not; the stall counts from here.
  if (v.person && still_) still_->off_person_s = now_s;
  v.stalled = stalled_ = stalled_ && !v.person;
  // A box cut off by both the top and the bottom edge is a person too near
  // for the detector to see whole (HOG found the human figures 0 times in
  // 600 at 0.8-1.0 m, even padded): a miss there says little, so only the
  // longest run declares the target absent (a box on background that tall
  // is still lost, later).
  const bool cut_off_both_ends = box.y_px <= 0.0 && box.bottom_px() >= static_cast<double>(frame.rows);
  v.absent = armed_ &&
             (v.slid_off || misses_ >= (cut_off_both_ends ? params_.presence_max_misses : misses_needed()));
  last_checked_ = v;
  return v;
}

}  // namespace followd::redetect
