// SPDX-License-Identifier: Apache-2.0
#pragma once
// An in-memory V4L2 "kernel" for the camera's error paths: it streams frames
// the test produces, and can vanish (ENODEV, POLLERR), come back, fail one
// ioctl with a chosen errno, refuse formats or grant too few buffers.
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <map>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "hal/linux/v4l2_device.hpp"

namespace followd::testing {

class FakeV4l2Device final : public hal::v4l2::V4l2Device {
 public:
  static constexpr off_t kPage = 4096;

  // --- knobs ---
  bool offers_mjpeg = true;
  std::uint32_t max_buffers = 8;
  std::uint32_t timestamp_flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
  int open_calls = 0;

  void fail_next(unsigned long request, int err) { fail_[request] = err; }
  void vanish() {
    present_ = false;
    ++generation_;
  }
  void reappear() { present_ = true; }
  /// The kernel captures a frame of grey `level` into the oldest queued
  /// buffer (or drops it when none is queued, leaving a sequence gap).
  void produce(std::uint8_t level, std::int64_t stamp_ns, std::uint32_t extra_flags = 0) {
    const std::uint32_t seq = sequence_++;
    if (queued_.empty()) return;
    const std::uint32_t index = queued_.front();
    queued_.pop_front();
    auto& mem = memory_[index];
    std::uint32_t used = 0;
    if (fourcc_ == V4L2_PIX_FMT_YUYV) {
      for (std::size_t i = 0; i + 1 < mem.size(); i += 2) {
        mem[i] = level;    // Y
        mem[i + 1] = 128;  // U / V: no colour
      }
      used = 2 * width_ * height_;
    } else {
      std::vector<std::uint8_t> jpeg;
      cv::imencode(
          ".jpg",
          cv::Mat(static_cast<int>(height_), static_cast<int>(width_), CV_8UC3, cv::Scalar::all(level)),
          jpeg);
      std::memcpy(mem.data(), jpeg.data(), std::min(jpeg.size(), mem.size()));
      used = static_cast<std::uint32_t>(std::min(jpeg.size(), mem.size()));
    }
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = index;
    b.bytesused = used;
    b.sequence = seq;
    b.flags = timestamp_flags | V4L2_BUF_FLAG_DONE | extra_flags;
    b.timestamp.tv_sec = static_cast<time_t>(stamp_ns / 1'000'000'000);
    b.timestamp.tv_usec = static_cast<suseconds_t>((stamp_ns % 1'000'000'000) / 1000);
    done_.push_back(b);
  }
  [[nodiscard]] std::size_t mapped() const { return mapped_; }
  [[nodiscard]] bool streaming() const { return streaming_; }

  // --- V4l2Device ---
  int open(const char*, int) override {
    ++open_calls;
    if (!present_) return errno = ENOENT, -1;
    fd_generation_ = generation_;
    return kFd;
  }
  int close(int fd) override { return fd == kFd ? 0 : (errno = EBADF, -1); }
  void* mmap(std::size_t length, int, off_t offset) override {
    const auto i = static_cast<std::size_t>(offset / kPage);
    if (dead() || i >= memory_.size() || length > memory_[i].size()) return errno = ENODEV, MAP_FAILED;
    ++mapped_;
    return memory_[i].data();
  }
  int munmap(void*, std::size_t) override {
    if (mapped_ > 0) --mapped_;
    return 0;
  }
  int poll(pollfd* fds, nfds_t, int) override {
    if (dead()) return fds[0].revents = POLLERR, 1;
    fds[0].revents = done_.empty() ? 0 : POLLIN;
    return done_.empty() ? 0 : 1;
  }
  int ioctl(int fd, unsigned long request, void* arg) override {
    if (fd != kFd) return errno = EBADF, -1;
    if (dead()) return errno = ENODEV, -1;
    if (auto it = fail_.find(request); it != fail_.end()) {
      errno = it->second;
      fail_.erase(it);
      return -1;
    }
    switch (request) {
      case VIDIOC_QUERYCAP: {
        auto* cap = static_cast<v4l2_capability*>(arg);
        *cap = {};
        cap->capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
        return 0;
      }
      case VIDIOC_S_FMT: {
        auto* f = static_cast<v4l2_format*>(arg);
        if (f->fmt.pix.pixelformat != V4L2_PIX_FMT_YUYV &&
            !(offers_mjpeg && f->fmt.pix.pixelformat == V4L2_PIX_FMT_MJPEG)) {
          f->fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;  // what real drivers do: substitute
        }
        fourcc_ = f->fmt.pix.pixelformat;
        width_ = f->fmt.pix.width;
        height_ = f->fmt.pix.height;
        f->fmt.pix.bytesperline = fourcc_ == V4L2_PIX_FMT_YUYV ? 2 * width_ : 0;
        f->fmt.pix.sizeimage = 2 * width_ * height_ + 4096;
        return 0;
      }
      case VIDIOC_S_PARM:
        return 0;  // keeps the requested timeperframe
      case VIDIOC_REQBUFS: {
        auto* r = static_cast<v4l2_requestbuffers*>(arg);
        r->count = std::min(r->count, max_buffers);
        memory_.assign(r->count, std::vector<std::uint8_t>(2 * width_ * height_ + 4096));
        queued_.clear();
        done_.clear();
        return 0;
      }
      case VIDIOC_QUERYBUF: {
        auto* b = static_cast<v4l2_buffer*>(arg);
        if (b->index >= memory_.size()) return errno = EINVAL, -1;
        b->length = static_cast<std::uint32_t>(memory_[b->index].size());
        b->m.offset = static_cast<std::uint32_t>(b->index * kPage);
        return 0;
      }
      case VIDIOC_QBUF:
        queued_.push_back(static_cast<v4l2_buffer*>(arg)->index);
        return 0;
      case VIDIOC_DQBUF: {
        if (done_.empty()) return errno = EAGAIN, -1;
        *static_cast<v4l2_buffer*>(arg) = done_.front();
        done_.pop_front();
        return 0;
      }
      case VIDIOC_STREAMON:
        streaming_ = true;
        return 0;
      case VIDIOC_STREAMOFF:
        streaming_ = false;
        queued_.clear();
        done_.clear();
        return 0;
      default:
        return errno = ENOTTY, -1;
    }
  }

 private:
  static constexpr int kFd = 42;
  [[nodiscard]] bool dead() const { return !present_ || fd_generation_ != generation_; }
  bool present_ = true;
  int generation_ = 0;
  int fd_generation_ = 0;
  std::map<unsigned long, int> fail_;
  std::vector<std::vector<std::uint8_t>> memory_;
  std::deque<std::uint32_t> queued_;
  std::deque<v4l2_buffer> done_;
  std::uint32_t fourcc_ = V4L2_PIX_FMT_YUYV, width_ = 0, height_ = 0, sequence_ = 0;
  std::size_t mapped_ = 0;
  bool streaming_ = false;
};

}  // namespace followd::testing
