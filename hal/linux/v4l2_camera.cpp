// SPDX-License-Identifier: Apache-2.0
#include "hal/linux/v4l2_camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <thread>

#include <opencv2/imgproc.hpp>

namespace followd::hal::v4l2 {

namespace {

std::uint32_t fourcc_of(const std::string& name) {
  return name == "YUYV" ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_MJPEG;
}

std::string fourcc_name(std::uint32_t f) {
  std::string s(4, ' ');
  for (std::size_t i = 0; i < 4; ++i) s[i] = static_cast<char>((f >> (8U * i)) & 0xFFU);
  return s;
}

core::Timestamp from_timeval(const timeval& tv) {
  return core::from_ns(static_cast<std::int64_t>(tv.tv_sec) * 1'000'000'000 +
                       static_cast<std::int64_t>(tv.tv_usec) * 1000);
}

int to_ms(core::Duration d) {
  return static_cast<int>(
      std::clamp<std::int64_t>(std::chrono::duration_cast<std::chrono::milliseconds>(d).count(), 0, 60'000));
}

}  // namespace

V4l2Device& V4l2Camera::system_device() {
  static SystemV4l2Device device;
  return device;
}

V4l2Camera::V4l2Camera(const CameraSourceParams& p, V4l2Device& device)
    : params_(p), dev_(device), retry_delay_(std::chrono::milliseconds(p.retry_initial_ms)) {}

V4l2Camera::~V4l2Camera() { teardown(); }

Status V4l2Camera::fail(std::string message) {
  error_ = "v4l2 " + params_.device + ": " + std::move(message);
  return Status::kUnavailable;
}

int V4l2Camera::xioctl(unsigned long request, void* arg) { return dev_.ioctl(fd_, request, arg); }

Status V4l2Camera::open_and_negotiate() {
  fd_ = dev_.open(params_.device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) return fail(std::string("cannot open: ") + std::strerror(errno));

  v4l2_capability cap{};
  if (xioctl(VIDIOC_QUERYCAP, &cap) != 0) {
    const int err = errno;
    teardown();
    return fail(std::string("VIDIOC_QUERYCAP failed (not a V4L2 device?): ") + std::strerror(err));
  }
  const std::uint32_t caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0 || (caps & V4L2_CAP_STREAMING) == 0) {
    teardown();
    return fail("not a streaming video capture device");
  }

  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<std::uint32_t>(params_.width_px);
  fmt.fmt.pix.height = static_cast<std::uint32_t>(params_.height_px);
  fmt.fmt.pix.pixelformat = fourcc_of(params_.pixel_format);
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(VIDIOC_S_FMT, &fmt) != 0) {
    const int err = errno;
    teardown();
    return fail(std::string("VIDIOC_S_FMT failed: ") + std::strerror(err));
  }
  // Drivers substitute a format they support instead of failing: check.
  if (fmt.fmt.pix.pixelformat != fourcc_of(params_.pixel_format)) {
    teardown();
    return fail("pixel format " + params_.pixel_format + " not offered (driver chose " +
                fourcc_name(fmt.fmt.pix.pixelformat) + ")");
  }
  format_.width_px = fmt.fmt.pix.width;
  format_.height_px = fmt.fmt.pix.height;
  format_.pixel_format = fmt.fmt.pix.pixelformat;
  format_.bytes_per_line = fmt.fmt.pix.bytesperline != 0 ? fmt.fmt.pix.bytesperline : 2 * fmt.fmt.pix.width;

  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  parm.parm.capture.timeperframe.numerator = 1000;
  parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::lround(params_.fps * 1000.0));
  format_.fps = 0.0;
  // A driver without frame-rate control is not an error: it runs at its rate.
  if (xioctl(VIDIOC_S_PARM, &parm) == 0 && parm.parm.capture.timeperframe.numerator != 0) {
    format_.fps = static_cast<double>(parm.parm.capture.timeperframe.denominator) /
                  parm.parm.capture.timeperframe.numerator;
  }

  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(params_.buffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(VIDIOC_REQBUFS, &req) != 0) {
    const int err = errno;
    teardown();
    return fail(std::string("VIDIOC_REQBUFS failed: ") + std::strerror(err));
  }
  if (req.count < 3) {
    teardown();
    return fail("driver granted " + std::to_string(req.count) + " buffers, need >= 3");
  }
  buffers_.assign(req.count, Buffer{});
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (xioctl(VIDIOC_QUERYBUF, &b) != 0) {
      const int err = errno;
      teardown();
      return fail(std::string("VIDIOC_QUERYBUF failed: ") + std::strerror(err));
    }
    void* p = dev_.mmap(b.length, fd_, static_cast<off_t>(b.m.offset));
    if (p == MAP_FAILED) {
      const int err = errno;
      teardown();
      return fail(std::string("mmap of a capture buffer failed: ") + std::strerror(err));
    }
    buffers_[i] = {p, b.length};
  }
  format_.buffers = req.count;
  return Status::kOk;
}

Status V4l2Camera::start_streaming() {
  for (std::uint32_t i = 0; i < buffers_.size(); ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (xioctl(VIDIOC_QBUF, &b) != 0) return fail(std::string("VIDIOC_QBUF failed: ") + std::strerror(errno));
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(VIDIOC_STREAMON, &type) != 0)
    return fail(std::string("VIDIOC_STREAMON failed: ") + std::strerror(errno));
  streaming_ = true;
  have_sequence_ = false;
  return Status::kOk;
}

void V4l2Camera::teardown() {
  // Best effort: on a vanished device every call fails; still free what we hold.
  if (fd_ >= 0 && streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    (void)xioctl(VIDIOC_STREAMOFF, &type);
  }
  streaming_ = false;
  for (auto& b : buffers_) {
    if (b.start != nullptr) (void)dev_.munmap(b.start, b.length);
  }
  const bool had_buffers = !buffers_.empty();
  buffers_.clear();
  if (fd_ >= 0) {
    if (had_buffers) {
      v4l2_requestbuffers req{};
      req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      req.memory = V4L2_MEMORY_MMAP;
      (void)xioctl(VIDIOC_REQBUFS, &req);  // count 0 releases the driver's buffers
    }
    (void)dev_.close(fd_);
  }
  fd_ = -1;
}

Status V4l2Camera::configure() {
  teardown();
  configured_ = false;
  error_.clear();
  if (Status s = open_and_negotiate(); s != Status::kOk) return s;
  configured_ = true;
  return Status::kOk;
}

Status V4l2Camera::activate() {
  if (!configured_) return Status::kNotActive;
  if (active_) return Status::kOk;
  if (fd_ < 0) {
    if (Status s = open_and_negotiate(); s != Status::kOk) return s;
  }
  if (Status s = start_streaming(); s != Status::kOk) {
    teardown();
    return s;
  }
  active_ = true;
  lost_ = false;
  return Status::kOk;
}

Status V4l2Camera::deactivate() {
  active_ = false;
  lost_ = false;
  teardown();
  return Status::kOk;
}

void V4l2Camera::mark_lost(const char* what, int err) {
  ++stats_.losses;
  lost_ = true;
  error_ = "v4l2 " + params_.device + ": lost (" + what + ": " + std::strerror(err) + "), retrying";
  teardown();
  retry_delay_ = std::chrono::milliseconds(params_.retry_initial_ms);
  next_retry_ = core::MonotonicClock::now() + retry_delay_;
}

bool V4l2Camera::try_reconnect(core::Duration timeout) {
  const core::Timestamp now = core::MonotonicClock::now();
  if (next_retry_ > now) {
    // Wait for the retry slot only if it falls inside this grab's time-out.
    if (next_retry_ - now > timeout) {
      std::this_thread::sleep_for(timeout);
      return false;
    }
    std::this_thread::sleep_until(std::chrono::steady_clock::now() + (next_retry_ - now));
  }
  if (open_and_negotiate() == Status::kOk && start_streaming() == Status::kOk) {
    lost_ = false;
    ++stats_.reconnects;
    retry_delay_ = std::chrono::milliseconds(params_.retry_initial_ms);
    error_ = "v4l2 " + params_.device + ": reconnected after a loss";
    return true;
  }
  teardown();
  retry_delay_ = std::min<core::Duration>(2 * retry_delay_, std::chrono::milliseconds(params_.retry_max_ms));
  next_retry_ = core::MonotonicClock::now() + retry_delay_;
  return false;
}

bool V4l2Camera::convert(const Buffer& b, std::uint32_t bytes_used, cv::Mat& out) {
  const auto w = static_cast<int>(format_.width_px);
  const auto h = static_cast<int>(format_.height_px);
  if (format_.pixel_format == V4L2_PIX_FMT_YUYV) {
    if (bytes_used < static_cast<std::size_t>(format_.bytes_per_line) * format_.height_px ||
        b.length < bytes_used) {
      return false;
    }
    const cv::Mat yuyv(h, w, CV_8UC2, b.start, format_.bytes_per_line);
    cv::cvtColor(yuyv, out, cv::COLOR_YUV2BGR_YUYV);
    return true;
  }
  return bytes_used <= b.length && decode_jpeg(static_cast<const std::uint8_t*>(b.start), bytes_used, out);
}

std::optional<Frame> V4l2Camera::grab(core::Duration timeout) {
  if (!active_) return std::nullopt;
  if (lost_ && !try_reconnect(timeout)) return std::nullopt;

  pollfd pfd{fd_, POLLIN, 0};
  const int ready = dev_.poll(&pfd, 1, to_ms(timeout));
  if (ready < 0) {
    if (errno == EINTR) return std::nullopt;
    mark_lost("poll", errno);
    return std::nullopt;
  }
  if (ready == 0) return std::nullopt;
  if ((pfd.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) {
    mark_lost("poll", ENODEV);
    return std::nullopt;
  }

  // Drain: keep the newest filled buffer, give every older one straight back.
  v4l2_buffer newest{};
  bool have = false;
  for (;;) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (xioctl(VIDIOC_DQBUF, &b) != 0) {
      if (errno == EAGAIN) break;
      mark_lost("VIDIOC_DQBUF", errno);
      return std::nullopt;
    }
    if (b.index >= buffers_.size()) {
      mark_lost("VIDIOC_DQBUF", EINVAL);
      return std::nullopt;
    }
    // Frames the kernel itself skipped (no free buffer) show as gaps in its
    // sequence numbers.
    if (have_sequence_ && b.sequence > last_sequence_ + 1) stats_.dropped += b.sequence - last_sequence_ - 1;
    have_sequence_ = true;
    last_sequence_ = b.sequence;
    if (have) {
      ++stats_.dropped;
      if (xioctl(VIDIOC_QBUF, &newest) != 0) {
        mark_lost("VIDIOC_QBUF", errno);
        return std::nullopt;
      }
    }
    newest = b;
    have = true;
  }
  if (!have) return std::nullopt;

  Frame frame;
  const bool monotonic = (newest.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
  if (monotonic) {
    frame.stamp = from_timeval(newest.timestamp);
  } else {
    ++stats_.non_monotonic_stamps;
    frame.stamp = core::MonotonicClock::now();
  }
  frame.seq = newest.sequence;
  const bool ok = (newest.flags & V4L2_BUF_FLAG_ERROR) == 0 &&
                  convert(buffers_[newest.index], newest.bytesused, frame.image);
  if (xioctl(VIDIOC_QBUF, &newest) != 0) {
    mark_lost("VIDIOC_QBUF", errno);
    return std::nullopt;
  }
  if (!ok) {
    ++stats_.corrupt;
    return std::nullopt;
  }
  ++stats_.frames;
  return frame;
}

}  // namespace followd::hal::v4l2
