// SPDX-License-Identifier: Apache-2.0
#pragma once
// Procedural textures for the simulator (no image files to ship): surfaces
// get enough structure for the tracker's HOG/colour features to bite on.
#include <random>
#include <string_view>

#include <opencv2/core.hpp>

namespace followd::sim {

/// A surface texture: brick | concrete | hedge | poster | glass | metal | bark | leaves.
/// Posters show painted people (the detector's false positives).
[[nodiscard]] cv::Mat make_surface(std::string_view kind, cv::Size size, std::mt19937& rng);
/// A tileable square ground texture (side a power of two): paving | grass | asphalt.
[[nodiscard]] cv::Mat make_ground(std::string_view kind, int side_px, std::mt19937& rng);
/// Cloth with a pattern (plain | stripes | checks) in colour `bgr`.
[[nodiscard]] cv::Mat make_cloth(cv::Scalar bgr, std::string_view pattern, cv::Size size, std::mt19937& rng);
/// A head seen from behind (hair) or the front (face).
[[nodiscard]] cv::Mat make_head(bool front, cv::Scalar hair_bgr, cv::Scalar skin_bgr, std::mt19937& rng);
/// The texture scaled by a brightness factor (face shading).
[[nodiscard]] cv::Mat shaded(const cv::Mat& tex, double factor);

}  // namespace followd::sim
