// SPDX-License-Identifier: Apache-2.0
#pragma once
// V4L2 capture: open by path, negotiate size / pixel format (YUYV or MJPG) /
// frame rate, mmap streaming with >= 3 buffers, always the newest frame (the
// queue is drained, older frames re-queued and counted as dropped, as are
// gaps in the kernel's sequence numbers), kernel CLOCK_MONOTONIC stamps, and
// recovery when the device disappears: grab() reports the loss (nullopt,
// last_error()), tears down, and re-opens with exponential back-off from
// retry_initial_ms to retry_max_ms without ever throwing.
#include <cstdint>
#include <string>
#include <vector>

#include "hal/camera.hpp"
#include "hal/linux/v4l2_device.hpp"
#include "hal/params.hpp"

namespace followd::hal::v4l2 {

struct V4l2Stats {
  std::uint64_t frames = 0;      ///< delivered by grab()
  std::uint64_t dropped = 0;     ///< drained (newer one present) or missing from the kernel's sequence
  std::uint64_t corrupt = 0;     ///< V4L2_BUF_FLAG_ERROR, short or undecodable buffers
  std::uint64_t losses = 0;      ///< times the device vanished or failed mid-stream
  std::uint64_t reconnects = 0;  ///< successful re-opens after a loss
  std::uint64_t non_monotonic_stamps =
      0;  ///< frames stamped at dequeue: the driver's clock was not monotonic
};

/// What was actually negotiated (the driver may adjust the request).
struct V4l2Format {
  std::uint32_t width_px = 0;
  std::uint32_t height_px = 0;
  std::uint32_t pixel_format = 0;  ///< fourcc
  std::uint32_t bytes_per_line = 0;
  double fps = 0.0;  ///< 0 when the driver does not report it
  std::uint32_t buffers = 0;
};

class V4l2Camera final : public Camera {
 public:
  /// `device` must outlive the camera; the default is the real kernel.
  explicit V4l2Camera(const CameraSourceParams& p, V4l2Device& device = system_device());
  ~V4l2Camera() override;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  /// Opens and negotiates; kUnavailable (no such device, not a capture
  /// device, format refused, < 3 buffers) with last_error() naming the
  /// device and reason.
  Status configure() override;
  /// Queues the buffers and starts streaming.
  Status activate() override;
  /// Stops streaming, unmaps, closes. Idempotent.
  Status deactivate() override;

  /// Waits up to `timeout` for a frame and returns the newest one (BGR8,
  /// kernel stamp). nullopt: timeout, or the device is lost (then this call
  /// also tries a re-open when the back-off allows: a lost camera costs at
  /// most `timeout` per grab, never a crash).
  std::optional<Frame> grab(core::Duration timeout) override;
  [[nodiscard]] std::uint64_t dropped_frames() const override { return stats_.dropped; }
  [[nodiscard]] std::string last_error() const override { return error_; }

  [[nodiscard]] const V4l2Stats& stats() const { return stats_; }
  [[nodiscard]] const V4l2Format& format() const { return format_; }
  [[nodiscard]] bool lost() const { return lost_; }

  static V4l2Device& system_device();

 private:
  struct Buffer {
    void* start = nullptr;
    std::size_t length = 0;
  };
  Status open_and_negotiate();
  Status start_streaming();
  void teardown();
  void mark_lost(const char* what, int err);
  bool try_reconnect(core::Duration timeout);
  bool convert(const Buffer& b, std::uint32_t bytes_used, cv::Mat& out);
  Status fail(std::string message);
  int xioctl(unsigned long request, void* arg);

  CameraSourceParams params_;
  V4l2Device& dev_;
  int fd_ = -1;
  std::vector<Buffer> buffers_;
  V4l2Format format_;
  V4l2Stats stats_;
  bool configured_ = false;
  bool active_ = false;
  bool streaming_ = false;
  bool lost_ = false;
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
  core::Timestamp next_retry_{};
  core::Duration retry_delay_{};
  std::string error_;
};

/// Decodes a JPEG (MJPG frame) into BGR8 with libjpeg-turbo. Webcam MJPEG
/// often omits the Huffman tables; libjpeg-turbo supplies the standard ones.
/// False (out untouched) on any decode error; never aborts the process.
[[nodiscard]] bool decode_jpeg(const std::uint8_t* data, std::size_t size, cv::Mat& out);

}  // namespace followd::hal::v4l2
