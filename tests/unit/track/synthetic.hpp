// SPDX-License-Identifier: Apache-2.0
#pragma once
// Synthetic scenes for the tracker tests: a strongly textured background and
// a differently textured target pasted at a known box.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/geometry.hpp"

namespace followd::track::test {

/// Blurred uniform noise: texture at a scale of about `blur_px`.
inline cv::Mat texture(cv::Size size, int seed, double blur_px) {
  cv::Mat noise(size, CV_8UC3);
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat out;
  cv::GaussianBlur(noise, out, cv::Size(0, 0), blur_px);
  cv::normalize(out, out, 0, 255, cv::NORM_MINMAX);
  return out;
}

/// The background with `target` resized into `box` (image px, 0-based).
inline cv::Mat compose(const cv::Mat& background, const cv::Mat& target, const core::Box& box) {
  cv::Mat frame = background.clone();
  const cv::Rect r(static_cast<int>(std::lround(box.x_px)), static_cast<int>(std::lround(box.y_px)),
                   static_cast<int>(std::lround(box.w_px)), static_cast<int>(std::lround(box.h_px)));
  cv::Mat resized;
  cv::resize(target, resized, r.size(), 0, 0, cv::INTER_AREA);
  resized.copyTo(frame(r));
  return frame;
}

// A plain-coloured person (head, shirt, trousers; no texture inside) drawn
// into `box` over the background; parts outside the frame are clipped.
inline cv::Mat draw_person(const cv::Mat& background, const core::Box& box) {
  cv::Mat frame = background.clone();
  const auto pt = [&](double fx, double fy) {
    return cv::Point(static_cast<int>(std::lround(box.x_px + fx * box.w_px)),
                     static_cast<int>(std::lround(box.y_px + fy * box.h_px)));
  };
  cv::ellipse(frame, pt(0.5, 0.07),
              cv::Size(static_cast<int>(0.2 * box.w_px), static_cast<int>(0.07 * box.h_px)), 0.0, 0.0, 360.0,
              cv::Scalar(60, 90, 150), cv::FILLED);
  cv::rectangle(frame, pt(0.0, 0.14), pt(1.0, 0.5), cv::Scalar(40, 40, 200), cv::FILLED);
  cv::rectangle(frame, pt(0.12, 0.5), pt(0.45, 1.0), cv::Scalar(80, 40, 40), cv::FILLED);
  cv::rectangle(frame, pt(0.55, 0.5), pt(0.88, 1.0), cv::Scalar(80, 40, 40), cv::FILLED);
  return frame;
}

}  // namespace followd::track::test
