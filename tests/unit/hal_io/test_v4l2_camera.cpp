// SPDX-License-Identifier: Apache-2.0
// The V4L2 camera against an in-memory kernel (fake_v4l2_device.hpp): format
// negotiation, newest-frame draining, stamps, and the error paths a real
// camera cannot be made to take on demand.
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "fake_v4l2_device.hpp"
#include "hal/linux/v4l2_camera.hpp"

using namespace std::chrono_literals;
using followd::hal::CameraSourceParams;
using followd::hal::Status;
using followd::hal::v4l2::decode_jpeg;
using followd::hal::v4l2::V4l2Camera;
using followd::testing::FakeV4l2Device;

namespace {

CameraSourceParams small(const char* format) {
  CameraSourceParams p;
  p.device = "/dev/video-fake";
  p.pixel_format = format;
  p.width_px = 64;
  p.height_px = 48;
  p.buffers = 4;
  p.retry_initial_ms = 10;
  p.retry_max_ms = 40;
  return p;
}

int grey(const cv::Mat& m) { return static_cast<int>(cv::mean(m)[0] + 0.5); }

/// YUYV is BT.601 video range: neutral chroma gives grey 1.164 (Y - 16).
int grey_of_luma(int y) { return static_cast<int>(1.164 * (y - 16) + 0.5); }

}  // namespace

TEST(V4l2Camera, negotiates_size_and_maps_every_buffer) {
  FakeV4l2Device dev;
  V4l2Camera cam(small("YUYV"), dev);
  ASSERT_EQ(cam.configure(), Status::kOk) << cam.last_error();
  EXPECT_EQ(cam.format().width_px, 64U);
  EXPECT_EQ(cam.format().height_px, 48U);
  EXPECT_EQ(cam.format().buffers, 4U);
  EXPECT_EQ(dev.mapped(), 4U);
  ASSERT_EQ(cam.activate(), Status::kOk);
  EXPECT_TRUE(dev.streaming());
  EXPECT_EQ(cam.deactivate(), Status::kOk);
  EXPECT_FALSE(dev.streaming());
  EXPECT_EQ(dev.mapped(), 0U);
}

TEST(V4l2Camera, delivers_the_newest_frame_and_counts_the_drained_ones) {
  FakeV4l2Device dev;
  V4l2Camera cam(small("YUYV"), dev);
  ASSERT_EQ(cam.configure(), Status::kOk);
  ASSERT_EQ(cam.activate(), Status::kOk);
  dev.produce(50, 1'000'000'000);
  dev.produce(100, 1'033'000'000);
  dev.produce(150, 1'066'000'000);
  auto f = cam.grab(10ms);
  ASSERT_TRUE(f.has_value()) << cam.last_error();
  EXPECT_EQ(f->seq, 2U);
  EXPECT_NEAR(grey(f->image), grey_of_luma(150), 1);  // 156
  EXPECT_EQ(f->image.type(), CV_8UC3);
  EXPECT_EQ(f->image.cols, 64);
  EXPECT_EQ(cam.dropped_frames(), 2U);
  // The two drained buffers went back to the queue: streaming continues.
  dev.produce(200, 1'100'000'000);
  ASSERT_TRUE(cam.grab(10ms).has_value());
}

TEST(V4l2Camera, monotonic_kernel_stamp_is_the_frame_stamp) {
  FakeV4l2Device dev;
  V4l2Camera cam(small("YUYV"), dev);
  ASSERT_EQ(cam.configure(), Status::kOk);
  ASSERT_EQ(cam.activate(), Status::kOk);
  dev.produce(80, 123'456'789'000);  // 123.456789 s; V4L2 carries microseconds
  auto f = cam.grab(10ms);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(followd::core::to_ns(f->stamp), 123'456'789'000);
  EXPECT_EQ(cam.stats().non_monotonic_stamps, 0U);
}

TEST(V4l2Camera, non_monotonic_driver_clock_falls_back_to_dequeue_time) {
  FakeV4l2Device dev;
  dev.timestamp_flags = V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN;
  V4l2Camera cam(small("YUYV"), dev);
  ASSERT_EQ(cam.configure(), Status::kOk);
  ASSERT_EQ(cam.activate(), Status::kOk);
  dev.produce(80, 5'000);  // a stamp of some other clock: must not be used
  const auto before = followd::core::MonotonicClock::now();
  auto f = cam.grab(10ms);
  ASSERT_TRUE(f.has_value());
  EXPECT_GE(f->stamp, before);
  EXPECT_EQ(cam.stats().non_monotonic_stamps, 1U);
}

TEST(V4l2Camera, kernel_sequence_gaps_count_as_dropped) {
  FakeV4l2Device dev;
  V4l2Camera cam(small("YUYV"), dev);
  ASSERT_EQ(cam.configure(), Status::kOk);
  ASSERT_EQ(cam.activate(), Status::kOk);
  for (int i = 0; i < 6; ++i)
    dev.produce(60, 1'000'000'000 + i);  // 4 buffers: frames 4 and 5 lost in the kernel
  ASSERT_TRUE(cam.grab(10ms).has_value());
  dev.produce(60, 2'000'000'000);  // sequence 6 after 3: a gap of 2
  auto f = cam.grab(10ms);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->seq, 6U);
  EXPECT_EQ(cam.dropped_frames(), 3U + 2U);  // 3 drained at the first grab, 2 never captured
}

TEST(V4l2Camera, mjpeg_frames_are_decoded_to_bgr) {
  FakeV4l2Device dev;
  V4l2Camera cam(small("MJPG"), dev);
  ASSERT_EQ(cam.configure(), Status::kOk) << cam.last_error();
  ASSERT_EQ(cam.activate(), Status::kOk);
  dev.produce(120, 1'000'000'000);
  auto f = cam.grab(10ms);
  ASSERT_TRUE(f.has_value()) << cam.last_error();
  EXPECT_EQ(f->image.cols, 64);
  EXPECT_EQ(f->image.rows, 48);
  EXPECT_NEAR(grey(f->image), 120, 2);  // flat JPEG keeps its level within +-2
}

TEST(V4l2Camera, refused_pixel_format_is_a_clear_configure_error) {
  FakeV4l2Device dev;
  dev.offers_mjpeg = false;
  V4l2Camera cam(small("MJPG"), dev);
  EXPECT_EQ(cam.configure(), Status::kUnavailable);
  EXPECT_NE(cam.last_error().find("MJPG not offered (driver chose YUYV)"), std::string::npos)
      << cam.last_error();
  EXPECT_EQ(cam.activate(), Status::kNotActive);
}

TEST(V4l2Camera, fewer_than_three_buffers_is_refused) {
  FakeV4l2Device dev;
  dev.max_buffers = 2;
  V4l2Camera cam(small("YUYV"), dev);
  EXPECT_EQ(cam.configure(), Status::kUnavailable);
  EXPECT_NE(cam.last_error().find("need >= 3"), std::string::npos) << cam.last_error();
  EXPECT_EQ(dev.mapped(), 0U);
}

TEST(V4l2Camera, missing_device_fails_configure_naming_it) {
  FakeV4l2Device dev;
  dev.vanish();
  V4l2Camera cam(small("YUYV"), dev);
  EXPECT_EQ(cam.configure(), Status::kUnavailable);
  EXPECT_NE(cam.last_error().find("/dev/video-fake: cannot open"), std::string::npos) << cam.last_error();
}

TEST(V4l2Camera, device_vanishing_mid_stream_is_reported_and_recovered) {
  FakeV4l2Device dev;
  V4l2Camera cam(small("YUYV"), dev);
  ASSERT_EQ(cam.configure(), Status::kOk);
  ASSERT_EQ(cam.activate(), Status::kOk);
  dev.produce(90, 1'000'000'000);
  ASSERT_TRUE(cam.grab(10ms).has_value());

  dev.vanish();  // unplugged: poll reports POLLERR, every ioctl ENODEV
  EXPECT_FALSE(cam.grab(10ms).has_value());
  EXPECT_TRUE(cam.lost());
  EXPECT_EQ(cam.stats().losses, 1U);
  EXPECT_NE(cam.last_error().find("lost"), std::string::npos) << cam.last_error();
  EXPECT_EQ(dev.mapped(), 0U);  // buffers released despite the dead device
  // Still absent: retries fail quietly (open returns ENOENT), no crash.
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(cam.grab(50ms).has_value());
  EXPECT_TRUE(cam.lost());

  dev.reappear();
  EXPECT_FALSE(cam.grab(100ms).has_value());  // this grab re-opens; no frame yet
  EXPECT_FALSE(cam.lost());
  EXPECT_EQ(cam.stats().reconnects, 1U);
  dev.produce(170, 3'000'000'000);
  auto f = cam.grab(10ms);
  ASSERT_TRUE(f.has_value()) << cam.last_error();
  EXPECT_NEAR(grey(f->image), grey_of_luma(170), 1);  // 179
}

TEST(V4l2Camera, back_off_keeps_a_lost_camera_from_hammering_open) {
  FakeV4l2Device dev;
  auto p = small("YUYV");
  p.retry_initial_ms = 60'000;  // first retry a minute after the loss
  p.retry_max_ms = 60'000;
  V4l2Camera cam(p, dev);
  ASSERT_EQ(cam.configure(), Status::kOk);
  ASSERT_EQ(cam.activate(), Status::kOk);
  dev.vanish();
  (void)cam.grab(0ms);
  const int opens = dev.open_calls;
  for (int i = 0; i < 20; ++i) EXPECT_FALSE(cam.grab(0ms).has_value());
  EXPECT_EQ(dev.open_calls, opens);  // no retry before the back-off expires
}

TEST(V4l2Camera, eio_from_dqbuf_is_a_loss_not_a_crash) {
  FakeV4l2Device dev;
  V4l2Camera cam(small("YUYV"), dev);
  ASSERT_EQ(cam.configure(), Status::kOk);
  ASSERT_EQ(cam.activate(), Status::kOk);
  dev.produce(90, 1'000'000'000);
  dev.fail_next(VIDIOC_DQBUF, EIO);
  EXPECT_FALSE(cam.grab(10ms).has_value());
  EXPECT_EQ(cam.stats().losses, 1U);
  EXPECT_NE(cam.last_error().find("VIDIOC_DQBUF"), std::string::npos) << cam.last_error();
  // The device is still there: the next grab after the back-off re-opens.
  EXPECT_FALSE(cam.grab(100ms).has_value());
  EXPECT_EQ(cam.stats().reconnects, 1U);
}

TEST(V4l2Camera, enodev_from_streamon_fails_activate_cleanly) {
  FakeV4l2Device dev;
  V4l2Camera cam(small("YUYV"), dev);
  ASSERT_EQ(cam.configure(), Status::kOk);
  dev.fail_next(VIDIOC_STREAMON, ENODEV);
  EXPECT_EQ(cam.activate(), Status::kUnavailable);
  EXPECT_NE(cam.last_error().find("VIDIOC_STREAMON"), std::string::npos);
  EXPECT_EQ(dev.mapped(), 0U);
  EXPECT_EQ(cam.activate(), Status::kOk);  // a second attempt re-opens and streams
}

TEST(V4l2Camera, buffer_flagged_as_error_is_counted_corrupt) {
  FakeV4l2Device dev;
  V4l2Camera cam(small("YUYV"), dev);
  ASSERT_EQ(cam.configure(), Status::kOk);
  ASSERT_EQ(cam.activate(), Status::kOk);
  dev.produce(90, 1'000'000'000, V4L2_BUF_FLAG_ERROR);
  EXPECT_FALSE(cam.grab(10ms).has_value());
  EXPECT_EQ(cam.stats().corrupt, 1U);
  EXPECT_EQ(cam.stats().losses, 0U);
}

TEST(JpegDecode, seeded_garbage_and_truncated_jpegs_fail_cleanly) {
  std::vector<std::uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", cv::Mat(32, 32, CV_8UC3, cv::Scalar(10, 20, 30)), jpeg));
  cv::Mat out;
  ASSERT_TRUE(decode_jpeg(jpeg.data(), jpeg.size(), out));
  EXPECT_EQ(out.cols, 32);
  std::mt19937 rng(99);
  std::uniform_int_distribution<int> byte(0, 255);
  int decoded = 0;
  for (int i = 0; i < 2000; ++i) {
    std::vector<std::uint8_t> bad = jpeg;
    bad.resize(std::uniform_int_distribution<std::size_t>(0, jpeg.size())(rng));
    for (int k = 0; k < 8 && !bad.empty(); ++k) {
      bad[std::uniform_int_distribution<std::size_t>(0, bad.size() - 1)(rng)] =
          static_cast<std::uint8_t>(byte(rng));
    }
    cv::Mat m;
    if (decode_jpeg(bad.data(), bad.size(), m)) {
      ++decoded;
      ASSERT_EQ(m.type(), CV_8UC3);
    }
  }
  // Reaching here is the test: no crash, no abort. Most mangled frames fail.
  EXPECT_LT(decoded, 2000);
}
