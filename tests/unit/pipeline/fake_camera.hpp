// SPDX-License-Identifier: Apache-2.0
#pragma once
// A camera for pipeline tests: `count` blank frames, one per `period` of the
// given clock (or as fast as grabbed when period is zero), then end of stream.
#include <atomic>
#include <chrono>

#include "hal/camera.hpp"
#include "hal/clock.hpp"

namespace followd::app::testing {

class FakeCamera final : public hal::Camera {
 public:
  FakeCamera(hal::Clock& clock, std::uint64_t count, core::Duration period)
      : clock_(clock), count_(count), period_(period), image_(120, 160, CV_8UC3, cv::Scalar(0, 0, 0)) {}
  hal::Status configure() override { return hal::Status::kOk; }
  hal::Status activate() override {
    start_ = clock_.now();
    active_ = true;
    return hal::Status::kOk;
  }
  hal::Status deactivate() override {
    active_ = false;
    deactivated_.store(true);
    return hal::Status::kOk;
  }
  std::optional<hal::Frame> grab(core::Duration timeout) override {
    if (!active_ || next_ >= count_) {
      if (timeout.count() > 0)
        clock_.sleep_until(clock_.now() + std::min(timeout, core::Duration(std::chrono::milliseconds(5))));
      return std::nullopt;
    }
    const core::Timestamp due = start_ + period_ * static_cast<std::int64_t>(next_);
    if (due > clock_.now() + timeout) {
      clock_.sleep_until(clock_.now() + timeout);
      return std::nullopt;
    }
    clock_.sleep_until(due);
    hal::Frame f;
    f.image = image_;  // shared, no copy
    f.stamp = due;
    f.seq = next_++;
    return f;
  }
  [[nodiscard]] std::uint64_t dropped_frames() const override { return 0; }
  [[nodiscard]] bool end_of_stream() const override { return next_ >= count_; }
  [[nodiscard]] bool deactivated() const { return deactivated_.load(); }

 private:
  hal::Clock& clock_;
  std::uint64_t count_;
  core::Duration period_;
  cv::Mat image_;
  bool active_ = false;
  core::Timestamp start_{};
  std::atomic<std::uint64_t> next_{0};
  std::atomic<bool> deactivated_{false};
};

}  // namespace followd::app::testing
