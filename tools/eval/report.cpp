// SPDX-License-Identifier: Apache-2.0
#include "report.hpp"

#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace followd::eval {

namespace fs = std::filesystem;

Scores TrackerResults::mean() const {
  Scores m;
  if (sequences.empty()) return m;
  for (const auto& [name, s] : sequences) {
    m.prec20 += s.prec20;
    m.auc += s.auc;
    m.scale25 += s.scale25;
    m.fps += s.fps;
  }
  const auto n = static_cast<double>(sequences.size());
  m.prec20 /= n;
  m.auc /= n;
  m.scale25 /= n;
  m.fps /= n;
  return m;
}

std::string markdown_table(const Results& r) {
  std::string out = "| sequence | tracker | prec@20 | AUC | scale@25 | FPS |\n|---|---|---|---|---|---|\n";
  for (const auto& seq : r.sequence_order) {
    for (const auto& name : r.tracker_order) {
      const auto& t = r.trackers.at(name);
      const auto it = t.sequences.find(seq);
      if (it == t.sequences.end()) continue;
      const Scores& s = it->second;
      out += fmt::format("| {} | {} | {:.3f} | {:.3f} | {:.3f} | {:.0f} |\n", seq, name, s.prec20, s.auc,
                         s.scale25, s.fps);
    }
  }
  out += fmt::format("\nMean over {} sequences:\n\n", r.sequence_order.size());
  out += "| tracker | prec@20 | AUC | scale@25 | FPS |\n|---|---|---|---|---|\n";
  for (const auto& name : r.tracker_order) {
    const Scores m = r.trackers.at(name).mean();
    out +=
        fmt::format("| {} | {:.3f} | {:.3f} | {:.3f} | {:.0f} |\n", name, m.prec20, m.auc, m.scale25, m.fps);
  }
  return out;
}

namespace {
nlohmann::json to_json(const Scores& s) {
  return {{"prec20", s.prec20}, {"auc", s.auc}, {"scale25", s.scale25}, {"fps", s.fps}};
}
}  // namespace

bool write_json(const Results& r, const std::string& path) {
  nlohmann::json j;
  j["trackers"] = nlohmann::json::object();
  for (const auto& name : r.tracker_order) {
    const auto& t = r.trackers.at(name);
    nlohmann::json seqs = nlohmann::json::object();
    for (const auto& [seq, s] : t.sequences) seqs[seq] = to_json(s);
    j["trackers"][name] = {{"mean", to_json(t.mean())}, {"sequences", seqs}};
  }
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  return static_cast<bool>(out);
}

namespace {

// One OTB-style plot: a curve per tracker over x in [0, x_max].
bool plot(const Results& r, const std::string& file, const std::string& title, const std::string& x_label,
          double x_max, bool precision) {
  constexpr int kW = 720;
  constexpr int kH = 540;
  constexpr int kLeft = 60;
  constexpr int kRight = 230;
  constexpr int kTop = 40;
  constexpr int kBottom = 50;
  cv::Mat img(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  const int pw = kW - kLeft - kRight;
  const int ph = kH - kTop - kBottom;
  const auto px = [&](double x, double y) {
    return cv::Point(kLeft + static_cast<int>(std::lround(x / x_max * pw)),
                     kTop + static_cast<int>(std::lround((1.0 - y) * ph)));
  };
  cv::rectangle(img, px(0, 1), px(x_max, 0), cv::Scalar(0, 0, 0), 1);
  for (int i = 0; i <= 10; ++i) {
    const double y = 0.1 * i;
    cv::line(img, px(0, y), px(x_max, y), cv::Scalar(220, 220, 220), 1);
    cv::putText(img, fmt::format("{:.1f}", y), px(0, y) + cv::Point(-40, 5), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    const double x = x_max * 0.1 * i;
    cv::putText(img, precision ? fmt::format("{:.0f}", x) : fmt::format("{:.1f}", x),
                px(x, 0) + cv::Point(-10, 18), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  cv::putText(img, title, cv::Point(kLeft, 25), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  cv::putText(img, x_label, cv::Point(kLeft + pw / 2 - 60, kH - 12), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  static const cv::Scalar kColours[] = {{0, 0, 255},   {255, 0, 0},   {0, 160, 0}, {0, 140, 255},
                                        {160, 0, 160}, {128, 128, 0}, {0, 0, 0},   {90, 90, 200},
                                        {200, 90, 90}, {90, 200, 90}};
  int k = 0;
  for (const auto& name : r.tracker_order) {
    const auto& t = r.trackers.at(name);
    std::vector<Curves> all;
    for (const auto& [seq, c] : t.curves) all.push_back(c);
    const Curves m = mean_curves(all);
    const std::vector<double>& ys = precision ? m.precision : m.success;
    const cv::Scalar colour = kColours[k % 10];
    for (std::size_t i = 1; i < ys.size(); ++i) {
      const double x0 = x_max * static_cast<double>(i - 1) / static_cast<double>(ys.size() - 1);
      const double x1 = x_max * static_cast<double>(i) / static_cast<double>(ys.size() - 1);
      cv::line(img, px(x0, ys[i - 1]), px(x1, ys[i]), colour, 2, cv::LINE_AA);
    }
    const Scores s = t.mean();
    const std::string label =
        precision ? fmt::format("{} [{:.3f}]", name, s.prec20) : fmt::format("{} [{:.3f}]", name, s.auc);
    const cv::Point at(kW - kRight + 10, kTop + 20 + 22 * k);
    cv::line(img, at, at + cv::Point(20, 0), colour, 2);
    cv::putText(img, label, at + cv::Point(26, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    ++k;
  }
  return cv::imwrite(file, img);
}

}  // namespace

bool write_plots(const Results& r, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  const bool a =
      plot(r, (fs::path(dir) / "precision.png").string(), "Precision plot (one-pass, mean over sequences)",
           "location error threshold (px)", 50.0, true);
  const bool b = plot(r, (fs::path(dir) / "success.png").string(),
                      "Success plot (one-pass, mean over sequences)", "overlap threshold", 1.0, false);
  return a && b;
}

bool write_boxes(const std::string& dir, const std::string& tracker, const std::string& sequence,
                 const RunRecord& rec) {
  const fs::path folder = fs::path(dir) / tracker;
  std::error_code ec;
  fs::create_directories(folder, ec);
  std::ofstream out(folder / (sequence + ".txt"));
  for (const auto& r : rec.results) {
    out << fmt::format("{:.2f},{:.2f},{:.2f},{:.2f},{:.4f},{:.2f},{}\n", r.box.x_px + 1.0, r.box.y_px + 1.0,
                       r.box.w_px, r.box.h_px, r.peak, r.psr, r.lost ? 1 : 0);
  }
  return static_cast<bool>(out);
}

}  // namespace followd::eval
