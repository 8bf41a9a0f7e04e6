// SPDX-License-Identifier: Apache-2.0
#include "textures.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace followd::sim {
namespace {

double uniform(std::mt19937& rng, double a, double b) {
  return std::uniform_real_distribution<double>(a, b)(rng);
}

int uniform_int(std::mt19937& rng, int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); }

/// Adds smooth (blurred) and fine noise so flat colours get texture.
void add_noise(cv::Mat& img, double fine_sigma, double blotch_sigma, int blotch_px, std::mt19937& rng) {
  cv::theRNG().state = rng();
  cv::Mat fine(img.size(), CV_16SC3);
  cv::randn(fine, 0, fine_sigma);
  cv::Mat blotch(img.size(), CV_16SC3);
  cv::randn(blotch, 0, blotch_sigma);
  if (blotch_px > 1) cv::GaussianBlur(blotch, blotch, {0, 0}, blotch_px);
  cv::Mat acc;
  img.convertTo(acc, CV_16SC3);
  acc += fine + blotch;
  acc.convertTo(img, CV_8UC3);
}

void draw_figure(cv::Mat& img, cv::Point base, int height, std::mt19937& rng) {
  const cv::Scalar shirt(uniform(rng, 0, 255), uniform(rng, 0, 255), uniform(rng, 0, 255));
  const cv::Scalar legs(uniform(rng, 0, 120), uniform(rng, 0, 120), uniform(rng, 0, 120));
  const cv::Scalar skin(120, 160, 210);
  const int w = height / 4;
  const int head = height / 7;
  cv::rectangle(img, {base.x - w / 4 - w / 8, base.y - height / 2}, {base.x - w / 8, base.y}, legs,
                cv::FILLED);
  cv::rectangle(img, {base.x + w / 8, base.y - height / 2}, {base.x + w / 4 + w / 8, base.y}, legs,
                cv::FILLED);
  cv::rectangle(img, {base.x - w / 2, base.y - height + head}, {base.x + w / 2, base.y - height / 2}, shirt,
                cv::FILLED);
  cv::circle(img, {base.x, base.y - height + head / 2}, head / 2, skin, cv::FILLED);
}

}  // namespace

cv::Mat shaded(const cv::Mat& tex, double factor) {
  cv::Mat out;
  tex.convertTo(out, -1, factor, 0.0);
  return out;
}

cv::Mat make_surface(std::string_view kind, cv::Size size, std::mt19937& rng) {
  cv::Mat img(size, CV_8UC3);
  const int w = size.width, h = size.height;
  if (kind == "brick") {
    const cv::Scalar mortar(150, 160, 170);
    img.setTo(mortar);
    const int bh = std::max(4, h / 24), bw = std::max(8, w / 6);
    for (int row = 0; row * bh < h; ++row) {
      const int off = (row % 2) * bw / 2;
      for (int x = -bw + off; x < w; x += bw) {
        const cv::Scalar c(uniform(rng, 40, 70), uniform(rng, 60, 90), uniform(rng, 130, 180));
        cv::rectangle(img, {x + 1, row * bh + 1}, {x + bw - 2, row * bh + bh - 2}, c, cv::FILLED);
      }
    }
    add_noise(img, 6, 6, 4, rng);
  } else if (kind == "concrete") {
    const double g = uniform(rng, 140, 190);
    img.setTo(cv::Scalar(g, g, g + 5));
    add_noise(img, 8, 14, 6, rng);
    for (int i = 0; i < 3; ++i) {
      const int y = uniform_int(rng, 0, h - 1);
      cv::line(img, {0, y}, {w - 1, y}, cv::Scalar(g - 30, g - 30, g - 30), 1);
    }
  } else if (kind == "hedge" || kind == "leaves") {
    img.setTo(cv::Scalar(30, 90, 40));
    for (int i = 0; i < w * h / 40; ++i) {
      const cv::Point p(uniform_int(rng, 0, w - 1), uniform_int(rng, 0, h - 1));
      const cv::Scalar c(uniform(rng, 10, 60), uniform(rng, 70, 160), uniform(rng, 20, 80));
      cv::circle(img, p, uniform_int(rng, 1, 4), c, cv::FILLED);
    }
    add_noise(img, 6, 4, 2, rng);
  } else if (kind == "glass") {
    for (int y = 0; y < h; ++y) {
      const double a = static_cast<double>(y) / h;
      img.row(y).setTo(cv::Scalar(120 - 60 * a, 100 - 40 * a, 70 - 30 * a));
    }
    for (int x = 0; x < w; x += std::max(8, w / 3))
      cv::rectangle(img, {x, 0}, {x + 2, h - 1}, cv::Scalar(60, 60, 60), cv::FILLED);
    add_noise(img, 3, 8, 8, rng);
  } else if (kind == "metal") {
    const cv::Scalar c(uniform(rng, 30, 220), uniform(rng, 30, 220), uniform(rng, 30, 220));
    img.setTo(c);
    cv::rectangle(img, {0, h / 3}, {w - 1, h / 3 + h / 12}, c * 0.6, cv::FILLED);
    cv::rectangle(img, {w / 10, h / 12}, {w / 2, h / 4}, cv::Scalar(90, 80, 70), cv::FILLED);
    add_noise(img, 4, 5, 6, rng);
  } else if (kind == "bark") {
    img.setTo(cv::Scalar(40, 60, 85));
    for (int x = 0; x < w; x += 2) {
      const double d = uniform(rng, -20, 20);
      cv::line(img, {x, 0}, {x, h - 1}, cv::Scalar(40 + d, 60 + d, 85 + d), 1);
    }
    add_noise(img, 6, 6, 3, rng);
  } else {  // poster: a bright sheet with painted people and text blocks
    img.setTo(cv::Scalar(uniform(rng, 150, 250), uniform(rng, 150, 250), uniform(rng, 150, 250)));
    const int n = uniform_int(rng, 1, 3);
    for (int i = 0; i < n; ++i) draw_figure(img, {w * (2 * i + 1) / (2 * n), h * 9 / 10}, h * 6 / 10, rng);
    for (int i = 0; i < 3; ++i)
      cv::rectangle(img, {w / 8, h / 12 + i * h / 20}, {w * 7 / 8, h / 12 + i * h / 20 + h / 40},
                    cv::Scalar(30, 30, 30), cv::FILLED);
    add_noise(img, 3, 3, 4, rng);
  }
  return img;
}

cv::Mat make_ground(std::string_view kind, int side_px, std::mt19937& rng) {
  cv::Mat img(side_px, side_px, CV_8UC3);
  if (kind == "paving") {
    img.setTo(cv::Scalar(110, 115, 120));
    const int slab = side_px / 16;  // 0.5 m slabs at 64 px/m on a 512 px tile
    for (int y = 0; y < side_px; y += slab)
      for (int x = 0; x < side_px; x += slab) {
        const double g = uniform(rng, 130, 175);
        cv::rectangle(img, {x + 1, y + 1}, {x + slab - 2, y + slab - 2}, cv::Scalar(g - 5, g, g + 8),
                      cv::FILLED);
      }
    add_noise(img, 7, 6, 5, rng);
  } else if (kind == "grass") {
    img.setTo(cv::Scalar(40, 110, 60));
    add_noise(img, 14, 18, 10, rng);
  } else {
    img.setTo(cv::Scalar(70, 72, 75));
    add_noise(img, 10, 8, 6, rng);
  }
  // The slab grid is periodic in the tile; the noise seam every 8 m is not noticeable.
  return img;
}

cv::Mat make_cloth(cv::Scalar bgr, std::string_view pattern, cv::Size size, std::mt19937& rng) {
  cv::Mat img(size, CV_8UC3, bgr);
  if (pattern == "stripes") {
    const int band = std::max(2, size.height / 10);
    for (int y = 0; y < size.height; y += 2 * band)
      cv::rectangle(img, {0, y}, {size.width - 1, y + band - 1}, bgr * 0.45 + cv::Scalar(110, 110, 110),
                    cv::FILLED);
  } else if (pattern == "checks") {
    const int cell = std::max(2, size.width / 6);
    for (int y = 0; y < size.height; y += cell)
      for (int x = ((y / cell) % 2) * cell; x < size.width; x += 2 * cell)
        cv::rectangle(img, {x, y}, {x + cell - 1, y + cell - 1}, bgr * 0.5, cv::FILLED);
  }
  // Folds: a few darker vertical creases.
  for (int i = 0; i < 3; ++i) {
    const int x = uniform_int(rng, 0, size.width - 1);
    cv::line(img, {x, 0}, {x + uniform_int(rng, -3, 3), size.height - 1}, bgr * 0.7, 1);
  }
  add_noise(img, 5, 6, 3, rng);
  return img;
}

cv::Mat make_head(bool front, cv::Scalar hair_bgr, cv::Scalar skin_bgr, std::mt19937& rng) {
  cv::Mat img(32, 24, CV_8UC3, skin_bgr);
  if (front) {
    cv::rectangle(img, {0, 0}, {23, 7}, hair_bgr, cv::FILLED);
    cv::circle(img, {8, 13}, 1, cv::Scalar(30, 30, 30), cv::FILLED);
    cv::circle(img, {15, 13}, 1, cv::Scalar(30, 30, 30), cv::FILLED);
    cv::line(img, {9, 23}, {14, 23}, cv::Scalar(60, 60, 140), 1);
  } else {
    cv::rectangle(img, {0, 0}, {23, 24}, hair_bgr, cv::FILLED);
  }
  add_noise(img, 4, 3, 2, rng);
  return img;
}

}  // namespace followd::sim
