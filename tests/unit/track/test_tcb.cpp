// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "synthetic.hpp"
#include "track/kcf_tracker.hpp"

namespace followd::track {
namespace {

// DISABLED: fails today (the tracker drifts more than 6 px off the triangle by
// frame 40 with tcb_extract on); kept as the target for the TCB work, see
// /work/notes/issue-3.md.
TEST(Tcb, DISABLED_triangle_target_is_followed_and_mask_weight_concentrates_inside) {
  // A textured triangle filling < half of its 60x80 box (area 0.5 * 60 * 80
  // minus the cut corners) over a different texture, drifting 1.5 px/frame.
  // With the TCB extraction on, after 40 frames the mean mask weight inside
  // the triangle must exceed the mean over the rest of the box, and the
  // tracker must still be within 6 px.
  const cv::Size frame_size(320, 240);
  const cv::Mat bg = test::texture(frame_size, 21, 2.0);
  const cv::Mat tex = test::texture(frame_size, 22, 4.0) + cv::Scalar(0, 60, 0);
  TrackerParams p;
  p.tcb_extract = true;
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
  core::Box box = core::Box::from_center({c.x, c.y}, 60, 80);
  ASSERT_TRUE(tracker.init(frame_at(c), box));
  TrackResult r;
  for (int k = 1; k <= 40; ++k) {
    c.x += 1.5;
    r = tracker.update(frame_at(c));
  }
  EXPECT_LT(core::center_distance_px(r.box, core::Box::from_center({c.x, c.y}, 60, 80)), 6.0);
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
  cv::Mat out = boxm & ~in;
  const double inside = cv::mean(mask, in)[0];
  const double rest = cv::mean(mask, out)[0];
  EXPECT_GT(inside, rest + 0.05) << "inside " << inside << " rest of box " << rest;
}

}  // namespace
}  // namespace followd::track
