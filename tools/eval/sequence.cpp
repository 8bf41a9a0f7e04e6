// SPDX-License-Identifier: Apache-2.0
#include "sequence.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

namespace followd::eval {

namespace fs = std::filesystem;

std::optional<core::Box> parse_truth_line(const std::string& line) {
  std::string s = line;
  for (char& c : s) {
    if (c == ',' || c == '\t' || c == '\r') c = ' ';
  }
  std::istringstream in(s);
  double v[4];
  for (double& x : v) {
    if (!(in >> x)) return std::nullopt;
  }
  std::string rest;
  if (in >> rest) return std::nullopt;
  core::Box b{v[0] - 1.0, v[1] - 1.0, v[2], v[3]};
  if (!std::isfinite(b.x_px) || !std::isfinite(b.y_px) || !std::isfinite(b.w_px) || !std::isfinite(b.h_px) ||
      b.w_px < 0.0 || b.h_px < 0.0) {
    return std::nullopt;
  }
  return b;
}

std::optional<Sequence> load_sequence(const std::string& dir, std::string& error) {
  fs::path root(dir);
  while (!root.empty() && root.filename().empty()) root = root.parent_path();  // trailing '/'
  Sequence seq;
  seq.name = root.filename().string();
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    error = "not a folder";
    return std::nullopt;
  }
  std::ifstream gt(root / "groundtruth_rect.txt");
  if (!gt) {
    error = "no groundtruth_rect.txt";
    return std::nullopt;
  }
  std::string line;
  int line_no = 0;
  while (std::getline(gt, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto box = parse_truth_line(line);
    if (!box) {
      error = "groundtruth_rect.txt line " + std::to_string(line_no) + " is malformed: '" + line + "'";
      return std::nullopt;
    }
    seq.truth.push_back(*box);
  }
  if (seq.truth.empty()) {
    error = "groundtruth_rect.txt is empty";
    return std::nullopt;
  }
  for (std::size_t k = 1;; ++k) {
    char file[16];
    std::snprintf(file, sizeof file, "%04zu.jpg", k);
    const fs::path p = root / "img" / file;
    if (!fs::exists(p, ec)) break;
    cv::Mat img = cv::imread(p.string(), cv::IMREAD_COLOR);
    if (img.empty()) {
      error = "cannot decode " + p.string();
      return std::nullopt;
    }
    if (!seq.frames.empty() && img.size() != seq.frames.front().size()) {
      error = p.string() + " differs in size from the first frame";
      return std::nullopt;
    }
    seq.frames.push_back(std::move(img));
  }
  if (seq.frames.empty()) {
    error = "no images img/0001.jpg...";
    return std::nullopt;
  }
  if (seq.truth.size() < seq.frames.size()) {
    error = "ground truth has " + std::to_string(seq.truth.size()) + " lines for " +
            std::to_string(seq.frames.size()) + " frames";
    return std::nullopt;
  }
  seq.truth.resize(seq.frames.size());
  if (!seq.truth.front().valid()) {
    error = "the first ground-truth box is empty";
    return std::nullopt;
  }
  return seq;
}

}  // namespace followd::eval
