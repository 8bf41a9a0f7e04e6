// SPDX-License-Identifier: Apache-2.0
#pragma once
// OTB-layout sequences (../shared/data/README.md): NAME/img/0001.jpg...,
// NAME/groundtruth_rect.txt with 1-based "x,y,w,h" per frame.
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/geometry.hpp"

namespace followd::eval {

struct Sequence {
  std::string name;
  std::vector<cv::Mat> frames;   ///< decoded BGR, all the same size
  std::vector<core::Box> truth;  ///< 0-based boxes, one per frame
};

/// Parses one ground-truth line ("x,y,w,h", commas or white space, 1-based)
/// into a 0-based box; nullopt when malformed.
[[nodiscard]] std::optional<core::Box> parse_truth_line(const std::string& line);

/// Loads and decodes a whole sequence. On failure returns nullopt and says
/// why in `error` (missing folder, no images, malformed ground truth...).
[[nodiscard]] std::optional<Sequence> load_sequence(const std::string& dir, std::string& error);

}  // namespace followd::eval
