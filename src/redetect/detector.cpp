// SPDX-License-Identifier: Apache-2.0
#include "redetect/detector.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

namespace followd::redetect {

namespace {
constexpr double kWindowHeightPx = 128.0;  // the default people detector's window

/// Sorts hits by position, size, then weight, keeping each with its weight
/// (one weight per rectangle: scan_pyramid pairs them).
void canonical_order(std::vector<cv::Rect>& rects, std::vector<double>& weights) {
  std::vector<std::size_t> order(rects.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  const auto key = [&](std::size_t i) {
    return std::tuple(rects[i].y, rects[i].x, rects[i].height, rects[i].width, weights[i]);
  };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  std::vector<cv::Rect> r;
  std::vector<double> w;
  for (const std::size_t i : order) {
    r.push_back(rects[i]);
    w.push_back(weights[i]);
  }
  rects.swap(r);
  weights.swap(w);
}
}  // namespace

core::Box person_box_from_window(const cv::Rect2d& window) {
  return {window.x + 0.1 * window.width, window.y + 0.07 * window.height, 0.8 * window.width,
          0.8 * window.height};
}

HogPeopleDetector::HogPeopleDetector(const DetectorParams& params, double max_size_ratio)
    : params_(params), max_size_ratio_(max_size_ratio) {
  hog_.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
}

HogPeopleDetector::Plan HogPeopleDetector::plan(const SearchRegion& region) const {
  if (region.person_h_px <= 0.0) return {params_.upscale, static_cast<int>(params_.max_levels)};
  // Smallest expected person (h / ratio) fills the window exactly: levels
  // then only need to reach the largest (h * ratio), or max_levels.
  const double ratio = region.size_ratio > 0.0 ? region.size_ratio : max_size_ratio_;
  const double smallest = region.person_h_px / ratio;
  const double resize = std::clamp(params_.window_person_px / smallest, 0.2, 2.5);
  const double span = ratio * ratio;
  const int levels = static_cast<int>(std::ceil(std::log(span) / std::log(params_.scale_step))) + 1;
  return {resize, std::min(levels, static_cast<int>(params_.max_levels))};
}

double HogPeopleDetector::work(const SearchRegion& region) const {
  const Plan p = plan(region);
  double levels = 0.0;
  for (int l = 0; l < p.levels; ++l) levels += std::pow(params_.scale_step, -2.0 * l);
  return static_cast<double>(region.roi.area()) * p.resize * p.resize * levels;
}

void HogPeopleDetector::scan_pyramid(const cv::Mat& image, int levels, double hit_threshold, cv::Size stride,
                                     double scale_step) {
  // Not HOGDescriptor::detectMultiScale: it scans the levels in parallel and
  // appends a level's rectangles and then, in a second locked section, their
  // weights, so another level's hits can come in between and the weights land
  // on the wrong rectangles (CI, the same PETS frame twice: one walker scored
  // 3.13, then 2.45). The same pyramid here (scales scale_step^i while the
  // window fits, at most `levels`), each level into its own slot.
  const cv::Size window = hog_.winSize;
  std::size_t n = 0;
  double scale = 1.0;
  for (; n < static_cast<std::size_t>(std::max(1, levels)); ++n) {
    if (levels_.size() <= n) levels_.emplace_back();
    levels_[n].scale = scale;
    if (cvRound(image.cols / scale) < window.width || cvRound(image.rows / scale) < window.height ||
        scale_step <= 1.0)
      break;
    scale *= scale_step;
  }
  n = std::max<std::size_t>(n, 1);
  cv::parallel_for_(cv::Range(0, static_cast<int>(n)), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      Level& l = levels_[static_cast<std::size_t>(i)];
      const cv::Size size(cvRound(image.cols / l.scale), cvRound(image.rows / l.scale));
      if (size == image.size()) {
        l.image = image;
      } else {
        cv::resize(image, l.image, size, 0.0, 0.0, cv::INTER_LINEAR_EXACT);
      }
      hog_.detect(l.image, l.hits, l.weights, hit_threshold, stride, cv::Size(0, 0));
    }
  });
  // As detectMultiScale: windows clipped to the image, empty ones dropped.
  const cv::Rect bounds(0, 0, image.cols, image.rows);
  for (std::size_t i = 0; i < n; ++i) {
    const Level& l = levels_[i];
    const cv::Size win(cvRound(window.width * l.scale), cvRound(window.height * l.scale));
    for (std::size_t j = 0; j < l.hits.size(); ++j) {
      const cv::Rect r =
          cv::Rect(cvRound(l.hits[j].x * l.scale), cvRound(l.hits[j].y * l.scale), win.width, win.height) &
          bounds;
      if (r.empty()) continue;
      found_.push_back(r);
      weights_.push_back(j < l.weights.size() ? l.weights[j] : 0.0);
    }
  }
}

void HogPeopleDetector::detect(const cv::Mat& frame, const SearchRegion& region,
                               std::vector<Detection>& out) {
  out.clear();
  if (frame.empty()) return;
  const cv::Rect inside = region.roi & cv::Rect(0, 0, frame.cols, frame.rows);
  if (inside.empty()) return;
  const cv::Rect roi = region.roi;  // the part beyond the image is padded below
  const Plan p = plan(region);
  // The region must hold at least one window after resizing.
  const double min_side_px = kWindowHeightPx / p.resize;
  if (roi.height < min_side_px || roi.width < 0.5 * min_side_px) return;

  const cv::Mat view = frame(inside);
  if (view.channels() == 3) {
    cv::cvtColor(view, gray_, cv::COLOR_BGR2GRAY);
  } else {
    view.copyTo(gray_);
  }
  if (inside != roi) {
    // A region reaching beyond the image (the presence check's around a
    // person cut off by the image edge, presence_check.hpp): the edge
    // replicated continues the legs or body, so the window fits around them.
    cv::copyMakeBorder(gray_, scaled_, inside.y - roi.y, roi.br().y - inside.br().y, inside.x - roi.x,
                       roi.br().x - inside.br().x, cv::BORDER_REPLICATE);
    std::swap(gray_, scaled_);
  }
  if (std::abs(p.resize - 1.0) > 1e-3) {
    cv::resize(gray_, scaled_, cv::Size(), p.resize, p.resize,
               p.resize > 1.0 ? cv::INTER_LINEAR : cv::INTER_AREA);
  } else {
    std::swap(scaled_, gray_);
  }
  const int stride = static_cast<int>(params_.stride_px);
  found_.clear();
  weights_.clear();
  try {
    // Ungrouped, then grouped here on a canonical order.
    scan_pyramid(scaled_, p.levels, params_.hit_threshold, cv::Size(stride, stride), params_.scale_step);
    canonical_order(found_, weights_);
    hog_.groupRectangles(found_, weights_, 2, 0.2);
  } catch (const cv::Exception&) {
    return;  // a bad frame yields no candidates; the caller keeps searching
  }
  out.reserve(found_.size());
  for (std::size_t i = 0; i < found_.size(); ++i) {
    const cv::Rect2d w{roi.x + found_[i].x / p.resize, roi.y + found_[i].y / p.resize,
                       found_[i].width / p.resize, found_[i].height / p.resize};
    out.push_back({person_box_from_window(w), weights_[i]});
  }
  // The surest people first: they are verified first when the budget cannot
  // verify all. Ties by position, so the order is the same on every run.
  std::sort(out.begin(), out.end(), [](const Detection& a, const Detection& b) {
    if (a.score != b.score) return a.score > b.score;
    if (a.box.y_px != b.box.y_px) return a.box.y_px < b.box.y_px;
    return a.box.x_px < b.box.x_px;
  });
}

}  // namespace followd::redetect
