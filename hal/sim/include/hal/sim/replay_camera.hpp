// SPDX-License-Identifier: Apache-2.0
#pragma once
// Replays an OTB image folder (NAME/img/0001.jpg ...) or a video file as a
// Camera. Paced: frame k is due at activation + k / fps on the given Clock and
// grab() returns the newest due frame (older ones are skipped and counted as
// dropped, like a live camera with a slow consumer). Unpaced: every grab()
// returns the next frame at once. Stamps come from the Clock, so a
// SteppedClock gives reproducible stamps (frame k stamped start + k / fps).
#include <memory>
#include <string>
#include <vector>

#include <opencv2/videoio.hpp>

#include "hal/camera.hpp"
#include "hal/clock.hpp"
#include "hal/params.hpp"

namespace followd::hal::sim {

class ReplayCamera final : public Camera {
 public:
  /// Uses p.replay_path, p.replay_fps, p.replay_paced. The clock must outlive
  /// the camera.
  ReplayCamera(const CameraSourceParams& p, Clock& clock);

  /// Opens the source: the path may be an OTB sequence folder (with img/), an
  /// image folder itself, or a video file. kUnavailable with last_error()
  /// naming the path when nothing playable is there.
  Status configure() override;
  Status activate() override;
  Status deactivate() override;

  /// Not real-time (decodes a file). nullopt: not active, timeout before the
  /// next frame is due, end of stream, or a file that does not decode
  /// (last_error() says which file).
  std::optional<Frame> grab(core::Duration timeout) override;
  [[nodiscard]] std::uint64_t dropped_frames() const override { return dropped_; }
  [[nodiscard]] bool end_of_stream() const override { return next_ >= frame_count_; }
  [[nodiscard]] std::string last_error() const override { return error_; }

  [[nodiscard]] std::size_t frame_count() const { return frame_count_; }
  [[nodiscard]] double fps() const { return fps_; }

 private:
  Status fail(std::string message);
  bool read_frame(std::size_t index, cv::Mat& out);

  CameraSourceParams params_;
  Clock& clock_;
  std::vector<std::string> files_;  ///< image sequence; empty for a video
  cv::VideoCapture video_;
  std::size_t video_pos_ = 0;  ///< index of the next frame VideoCapture returns
  std::size_t frame_count_ = 0;
  double fps_ = 30.0;
  bool configured_ = false;
  bool active_ = false;
  core::Timestamp start_{};
  std::size_t next_ = 0;  ///< index of the next frame to deliver
  std::uint64_t dropped_ = 0;
  std::string error_;
};

}  // namespace followd::hal::sim
