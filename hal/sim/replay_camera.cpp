// SPDX-License-Identifier: Apache-2.0
#include "hal/sim/replay_camera.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <system_error>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace followd::hal::sim {

namespace fs = std::filesystem;

namespace {

constexpr double kImageFolderDefaultFps = 30.0;  // OTB records no rate; its clips are ~30 fps

bool is_image_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".bmp";
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

/// Images of a folder in frame order. Numeric names (OTB: 0001.jpg) are
/// sorted by number and must be consecutive: a gap would silently shift every
/// later frame against its ground truth, so it is an error.
std::string list_images(const fs::path& dir, std::vector<std::string>& out) {
  std::vector<fs::path> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && is_image_file(entry.path())) found.push_back(entry.path());
  }
  if (ec) return "cannot list " + dir.string() + ": " + ec.message();
  if (found.empty()) return "no images (.jpg/.png/.bmp) in " + dir.string();
  const bool numeric = std::all_of(found.begin(), found.end(),
                                   [](const fs::path& p) { return all_digits(p.stem().string()); });
  if (numeric) {
    std::sort(found.begin(), found.end(), [](const fs::path& a, const fs::path& b) {
      return std::stoull(a.stem().string()) < std::stoull(b.stem().string());
    });
    const auto first = std::stoull(found.front().stem().string());
    for (std::size_t i = 0; i < found.size(); ++i) {
      if (std::stoull(found[i].stem().string()) != first + i) {
        return "image sequence " + dir.string() + " has a gap: frame " + std::to_string(first + i) +
               " is missing";
      }
    }
  } else {
    std::sort(found.begin(), found.end());
  }
  out.clear();
  for (const auto& p : found) out.push_back(p.string());
  return {};
}

}  // namespace

ReplayCamera::ReplayCamera(const CameraSourceParams& p, Clock& clock) : params_(p), clock_(clock) {}

Status ReplayCamera::fail(std::string message) {
  error_ = std::move(message);
  return Status::kUnavailable;
}

Status ReplayCamera::configure() {
  configured_ = false;
  files_.clear();
  video_.release();
  error_.clear();
  const fs::path path(params_.replay_path);
  std::error_code ec;
  if (params_.replay_path.empty()) return fail("replay camera: no replay_path given");
  if (!fs::exists(path, ec)) return fail("replay camera: " + path.string() + " does not exist");

  if (fs::is_directory(path, ec)) {
    const fs::path dir = fs::is_directory(path / "img", ec) ? path / "img" : path;
    if (auto problem = list_images(dir, files_); !problem.empty()) return fail("replay camera: " + problem);
    frame_count_ = files_.size();
    fps_ = params_.replay_fps > 0.0 ? params_.replay_fps : kImageFolderDefaultFps;
    cv::Mat first;
    if (!read_frame(0, first)) return Status::kUnavailable;
  } else {
    // FFmpeg directly: predictable frame counts and rates, no GStreamer pipeline noise.
    if (!video_.open(path.string(), cv::CAP_FFMPEG))
      return fail("replay camera: cannot open video " + path.string());
    const double frames = video_.get(cv::CAP_PROP_FRAME_COUNT);
    const double recorded_fps = video_.get(cv::CAP_PROP_FPS);
    if (!(frames >= 1.0)) return fail("replay camera: " + path.string() + " reports no frames");
    frame_count_ = static_cast<std::size_t>(frames);
    fps_ = params_.replay_fps > 0.0 ? params_.replay_fps
           : recorded_fps > 0.0     ? recorded_fps
                                    : kImageFolderDefaultFps;
    video_pos_ = 0;
    cv::Mat first;
    if (!read_frame(0, first)) return Status::kUnavailable;
    // Rewind: activate() starts from frame 0.
    video_.set(cv::CAP_PROP_POS_FRAMES, 0.0);
    video_pos_ = 0;
  }
  configured_ = true;
  return Status::kOk;
}

Status ReplayCamera::activate() {
  if (!configured_) return Status::kNotActive;
  start_ = clock_.now();
  next_ = 0;
  dropped_ = 0;
  if (files_.empty()) {
    video_.set(cv::CAP_PROP_POS_FRAMES, 0.0);
    video_pos_ = 0;
  }
  active_ = true;
  return Status::kOk;
}

Status ReplayCamera::deactivate() {
  active_ = false;
  return Status::kOk;
}

bool ReplayCamera::read_frame(std::size_t index, cv::Mat& out) {
  if (!files_.empty()) {
    out = cv::imread(files_[index], cv::IMREAD_COLOR);
    if (out.empty()) {
      error_ = "replay camera: cannot decode image " + files_[index];
      return false;
    }
    return true;
  }
  // Video: skip forward without decoding, then decode the wanted frame.
  while (video_pos_ < index) {
    if (!video_.grab()) break;
    ++video_pos_;
  }
  if (video_pos_ == index && video_.read(out) && !out.empty()) {
    ++video_pos_;
    if (out.channels() == 1) cv::cvtColor(out, out, cv::COLOR_GRAY2BGR);
    return true;
  }
  // Container frame counts are estimates: a read failure ends the stream here.
  frame_count_ = std::min(frame_count_, index);
  error_ = "replay camera: " + params_.replay_path + " ended at frame " + std::to_string(index);
  return false;
}

std::optional<Frame> ReplayCamera::grab(core::Duration timeout) {
  if (!active_ || next_ >= frame_count_) return std::nullopt;
  auto due = [&](std::size_t k) { return start_ + core::from_seconds(static_cast<double>(k) / fps_); };
  std::size_t index = next_;
  core::Timestamp stamp{};
  if (params_.replay_paced) {
    core::Timestamp now = clock_.now();
    if (due(next_) > now) {
      if (due(next_) > now + timeout) {
        clock_.sleep_until(now + timeout);
        return std::nullopt;
      }
      clock_.sleep_until(due(next_));
      now = clock_.now();
    }
    // Newest frame already due; the 1e-9 absorbs rounding of k / fps.
    const double elapsed_frames = core::to_seconds(now - start_) * fps_ + 1e-9;
    const auto newest = static_cast<std::size_t>(std::max(0.0, std::floor(elapsed_frames)));
    index = std::clamp(newest, next_, frame_count_ - 1);
    dropped_ += index - next_;
    stamp = due(index);  // when a live camera would have captured it
  } else {
    stamp = clock_.now();
  }
  next_ = index + 1;
  Frame frame;
  if (!read_frame(index, frame.image)) return std::nullopt;
  frame.stamp = stamp;
  frame.seq = index;
  return frame;
}

}  // namespace followd::hal::sim
