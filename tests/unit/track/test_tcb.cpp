// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "synthetic.hpp"
#include "track/kcf_tracker.hpp"

namespace followd::track {
namespace {

struct TriangleRun {
  double error_px = 0.0;  ///< centre error after the last frame
  double inside = 0.0;    ///< mean mask weight inside the triangle
  double rest = 0.0;      ///< mean mask weight over the rest of the box
};

// A textured triangle filling < half of its 60x80 box (area 0.5 * 60 * 80
// minus the cut corners) over a different texture, drifting 1.5 px/frame for
// 40 frames.
TriangleRun run_triangle(const TrackerParams& p) {
  const cv::Size frame_size(320, 240);
  const cv::Mat bg = test::texture(frame_size, 21, 2.0);
  const cv::Mat tex = test::texture(frame_size, 22, 4.0) + cv::Scalar(0, 60, 0);
  KcfTracker tracker(p);
  const auto frame_at = [&](cv::Point2d c) {
    cv::Mat f = bg.clone();
    std::vector<cv::Point> tri{{static_cast<int>(c.x), static_cast<int>(c.y - 38)},
                               {static_cast<int>(c.x - 28), static_cast<int>(c.y + 38)},
                               {static_cast<int>(c.x + 28), static_cast<int>(c.y + 38)}};
    cv::Mat m = cv::Mat::zeros(frame_size, CV_8U);
    cv::fillPoly(m, std::vector<std::vector<cv::Point>>{tri}, 255);
    tex.copyTo(f, m);
    return f;
  };
  cv::Point2d c(100, 120);
  TriangleRun out;
  if (!tracker.init(frame_at(c), core::Box::from_center({c.x, c.y}, 60, 80))) return out;
  TrackResult r;
  for (int k = 1; k <= 40; ++k) {
    c.x += 1.5;
    r = tracker.update(frame_at(c));
  }
  out.error_px = core::center_distance_px(r.box, core::Box::from_center({c.x, c.y}, 60, 80));
  // Mask on the feature grid; the box spans grid / padding around the centre.
  const cv::Mat mask = tracker.mask();
  const double gw = mask.cols / p.padding;
  const double gh = mask.rows / p.padding;
  const cv::Point2d g0(0.5 * mask.cols, 0.5 * mask.rows);
  std::vector<cv::Point> tri{{static_cast<int>(g0.x), static_cast<int>(g0.y - 0.475 * gh)},
                             {static_cast<int>(g0.x - 0.467 * gw), static_cast<int>(g0.y + 0.475 * gh)},
                             {static_cast<int>(g0.x + 0.467 * gw), static_cast<int>(g0.y + 0.475 * gh)}};
  cv::Mat in = cv::Mat::zeros(mask.size(), CV_8U);
  cv::fillPoly(in, std::vector<std::vector<cv::Point>>{tri}, 255);
  cv::Mat boxm = cv::Mat::zeros(mask.size(), CV_8U);
  cv::rectangle(boxm,
                cv::Rect(static_cast<int>(g0.x - 0.5 * gw), static_cast<int>(g0.y - 0.5 * gh),
                         static_cast<int>(gw), static_cast<int>(gh)),
                255, cv::FILLED);
  const cv::Mat rest = boxm & ~in;
  out.inside = cv::mean(mask, in)[0];
  out.rest = cv::mean(mask, rest)[0];
  return out;
}

// The paper's motivating case. Measured (shipped defaults, basin chains on):
// extracted TCB mask 0.97 inside vs 0.72 over the rest of the box, error
// 5.3 px (dx -4.5: the static background still pulls the response back);
// person prior 0.95 vs 0.85, 4.6 px (its box grows 6 %: the scale filter is
// not masked); no mask at all: the tracker stays on the background (59 px).
// Before the basin chains, no extraction succeeded on this textured
// background (ridges everywhere, so ridge-linked chains wandered into it)
// and the test was disabled. Session 9 (scale_learning_rate 0.025 -> 0.01
// after a running mean of its first 1 / rate frames): 5.50 px (dx -4.7,
// dy 2.9, box 79 px tall), the error 3.5-7 px over the 40 frames as before.
// The fixed rate 0.01 without the running mean lost it (57 px: the start
// frame's background kept 2/3 of the scale model's weight), 0.015-0.02
// 7.1-7.6 px.
TEST(Tcb, triangle_target_is_followed_and_mask_weight_concentrates_inside) {
  // With the TCB extracted from D_F the tracker stays within 6 px (1.5 cells)
  // and the mask's weight concentrates inside the triangle more than the
  // person-shaped prior's does on the same scene: the contrast inside - rest
  // must beat the prior's by 0.05. Without any mask the same scene is lost
  // (> 20 px), so it is the mask that makes the difference.
  TrackerParams extracted;
  extracted.tcb_extract = true;
  TrackerParams prior;
  prior.tcb_extract = false;
  TrackerParams no_mask;
  no_mask.use_tcb_mask = false;
  const TriangleRun e = run_triangle(extracted);
  const TriangleRun q = run_triangle(prior);
  EXPECT_LT(e.error_px, 6.0);
  EXPECT_GT(e.inside, e.rest);
  EXPECT_GT(e.inside - e.rest, q.inside - q.rest + 0.05)
      << "extracted " << e.inside << " vs " << e.rest << ", prior " << q.inside << " vs " << q.rest;
  EXPECT_GT(run_triangle(no_mask).error_px, 20.0);
}

}  // namespace
}  // namespace followd::track
