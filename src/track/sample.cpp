// SPDX-License-Identifier: Apache-2.0
#include "track/sample.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace followd::track {

cv::Mat crop_region(const cv::Mat& bgr, const cv::Rect& region, cv::Mat& border) {
  const cv::Rect inside = region & cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (inside == region) return bgr(region);
  if (inside.area() == 0) {
    border.create(region.size(), bgr.type());
    border.setTo(cv::Scalar::all(0));
  } else {
    cv::copyMakeBorder(bgr(inside), border, inside.y - region.y, region.br().y - inside.br().y,
                       inside.x - region.x, region.br().x - inside.br().x, cv::BORDER_REPLICATE);
  }
  return border;
}

void sample_window(const cv::Mat& bgr, core::Point2 center, cv::Size2d window_px, cv::Size patch_size,
                   SampleScratch& s, cv::Mat& patch) {
  const double sx = window_px.width / (patch_size.width - 2);  // source px per patch px
  const double sy = window_px.height / (patch_size.height - 2);
  // Pixel centres sit at integer coordinates; box coordinates at pixel edges.
  const double cx = center.x_px - 0.5;
  const double cy = center.y_px - 0.5;
  if (sx <= 1.5 && sy <= 1.5) {
    const cv::Matx23d m(sx, 0.0, cx - sx * 0.5 * (patch_size.width - 1), 0.0, sy,
                        cy - sy * 0.5 * (patch_size.height - 1));
    cv::warpAffine(bgr, patch, m, patch_size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
    return;
  }
  // Strong down-sampling: average the integer region covering the window
  // (plus a margin for the shift) to about the patch resolution, then shift
  // it to the sub-pixel centre at that resolution.
  const double hw = 0.5 * patch_size.width * sx + 2.0 * sx;
  const double hh = 0.5 * patch_size.height * sy + 2.0 * sy;
  const cv::Rect region(static_cast<int>(std::floor(cx - hw)), static_cast<int>(std::floor(cy - hh)),
                        static_cast<int>(std::ceil(2.0 * hw)) + 1, static_cast<int>(std::ceil(2.0 * hh)) + 1);
  const cv::Mat src = crop_region(bgr, region, s.border);
  const cv::Size master_size(std::max(1, static_cast<int>(std::lround(region.width / sx))),
                             std::max(1, static_cast<int>(std::lround(region.height / sy))));
  cv::resize(src, s.master, master_size, 0.0, 0.0, cv::INTER_AREA);
  const double ax = static_cast<double>(s.master.cols) / region.width;  // exact resize ratios
  const double ay = static_cast<double>(s.master.rows) / region.height;
  // Patch px u -> source px cx + sx (u - (W-1)/2) -> master px.
  const double mx = sx * ax;
  const double my = sy * ay;
  const cv::Matx23d m(mx, 0.0, ax * (cx - region.x + 0.5) - 0.5 - mx * 0.5 * (patch_size.width - 1), 0.0, my,
                      ay * (cy - region.y + 0.5) - 0.5 - my * 0.5 * (patch_size.height - 1));
  cv::warpAffine(s.master, patch, m, patch_size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REPLICATE);
}

}  // namespace followd::track
