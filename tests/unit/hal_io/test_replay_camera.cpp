// SPDX-License-Identifier: Apache-2.0
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "hal/sim/replay_camera.hpp"
#include "hal/sim/stepped_clock.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using followd::hal::CameraSourceParams;
using followd::hal::Status;
using followd::hal::sim::ReplayCamera;
using followd::hal::sim::SteppedClock;

namespace {

/// A fresh temp folder per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() / ("followd-replay-" + std::to_string(::getpid()) + "-" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// Frame k is a uniform grey of level 20 * (k + 1), so a decoded frame tells
/// which file it came from (JPEG keeps a flat image's level within +-2).
cv::Mat synthetic_frame(int k) { return cv::Mat(24, 32, CV_8UC3, cv::Scalar::all(20.0 * (k + 1))); }

void write_otb_sequence(const fs::path& seq, int frames) {
  fs::create_directories(seq / "img");
  for (int k = 0; k < frames; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "%04d.jpg", k + 1);
    ASSERT_TRUE(cv::imwrite((seq / "img" / name).string(), synthetic_frame(k)));
  }
}

int grey_level(const cv::Mat& m) { return static_cast<int>(cv::mean(m)[0] + 0.5); }

CameraSourceParams replay_params(const fs::path& path, double fps, bool paced) {
  CameraSourceParams p;
  p.backend = "replay";
  p.replay_path = path.string();
  p.replay_fps = fps;
  p.replay_paced = paced;
  return p;
}

}  // namespace

TEST(ReplayCamera, otb_folder_plays_every_frame_in_order_with_paced_stamps) {
  TempDir tmp;
  write_otb_sequence(tmp.path() / "Synthetic", 5);
  SteppedClock clock;
  ReplayCamera cam(replay_params(tmp.path() / "Synthetic", 10.0, true), clock);
  ASSERT_EQ(cam.configure(), Status::kOk) << cam.last_error();
  EXPECT_EQ(cam.frame_count(), 5U);
  const auto start = clock.now();
  ASSERT_EQ(cam.activate(), Status::kOk);
  for (int k = 0; k < 5; ++k) {
    auto f = cam.grab(1s);
    ASSERT_TRUE(f.has_value()) << "frame " << k << ": " << cam.last_error();
    EXPECT_EQ(f->seq, static_cast<std::uint64_t>(k));
    EXPECT_NEAR(grey_level(f->image), 20 * (k + 1), 3);
    EXPECT_EQ(f->image.type(), CV_8UC3);
    // 10 fps: frame k is due k * 100 ms after activation; the stepped clock
    // sleeps exactly to that deadline.
    EXPECT_EQ(f->stamp - start, std::chrono::milliseconds(100 * k));
  }
  EXPECT_TRUE(cam.end_of_stream());
  EXPECT_FALSE(cam.grab(1s).has_value());
  EXPECT_EQ(cam.dropped_frames(), 0U);
}

TEST(ReplayCamera, slow_consumer_gets_newest_frame_and_drops_are_counted) {
  TempDir tmp;
  write_otb_sequence(tmp.path() / "S", 6);
  SteppedClock clock;
  ReplayCamera cam(replay_params(tmp.path() / "S", 10.0, true), clock);
  ASSERT_EQ(cam.configure(), Status::kOk) << cam.last_error();
  ASSERT_EQ(cam.activate(), Status::kOk);
  ASSERT_TRUE(cam.grab(1s).has_value());  // frame 0 at t = 0
  // 350 ms later frames 1, 2 and 3 are due (100, 200, 300 ms): the newest, 3,
  // is delivered and 1 and 2 are dropped.
  clock.advance(350ms);
  auto f = cam.grab(1s);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->seq, 3U);
  EXPECT_NEAR(grey_level(f->image), 80, 3);
  EXPECT_EQ(cam.dropped_frames(), 2U);
}

TEST(ReplayCamera, paced_grab_times_out_before_next_frame_is_due) {
  TempDir tmp;
  write_otb_sequence(tmp.path() / "S", 3);
  SteppedClock clock;
  ReplayCamera cam(replay_params(tmp.path() / "S", 10.0, true), clock);
  ASSERT_EQ(cam.configure(), Status::kOk);
  ASSERT_EQ(cam.activate(), Status::kOk);
  ASSERT_TRUE(cam.grab(1s).has_value());
  // Frame 1 is due in 100 ms; a 30 ms wait ends empty-handed.
  EXPECT_FALSE(cam.grab(30ms).has_value());
  EXPECT_FALSE(cam.end_of_stream());
  auto f = cam.grab(100ms);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->seq, 1U);
}

TEST(ReplayCamera, unpaced_replay_never_waits_on_the_clock) {
  TempDir tmp;
  write_otb_sequence(tmp.path() / "S", 4);
  SteppedClock clock;
  ReplayCamera cam(replay_params(tmp.path() / "S", 10.0, false), clock);
  ASSERT_EQ(cam.configure(), Status::kOk);
  const auto start = clock.now();
  ASSERT_EQ(cam.activate(), Status::kOk);
  for (std::uint64_t k = 0; k < 4; ++k) {
    auto f = cam.grab(0ms);
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(f->seq, k);
  }
  EXPECT_EQ(clock.now(), start);  // nobody slept
}

TEST(ReplayCamera, video_file_plays_at_its_recorded_rate) {
  TempDir tmp;
  const fs::path clip = tmp.path() / "clip.avi";
  {
    cv::VideoWriter w(clip.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, cv::Size(32, 24));
    ASSERT_TRUE(w.isOpened());
    for (int k = 0; k < 4; ++k) w.write(synthetic_frame(k));
  }
  SteppedClock clock;
  ReplayCamera cam(replay_params(clip, 0.0, true), clock);
  ASSERT_EQ(cam.configure(), Status::kOk) << cam.last_error();
  EXPECT_DOUBLE_EQ(cam.fps(), 25.0);
  const auto start = clock.now();
  ASSERT_EQ(cam.activate(), Status::kOk);
  int delivered = 0;
  while (auto f = cam.grab(1s)) {
    EXPECT_EQ(f->seq, static_cast<std::uint64_t>(delivered));
    EXPECT_NEAR(grey_level(f->image), 20 * (delivered + 1), 4);
    EXPECT_EQ(f->stamp - start, std::chrono::milliseconds(40 * delivered));  // 25 fps
    ++delivered;
  }
  EXPECT_EQ(delivered, 4);
  EXPECT_TRUE(cam.end_of_stream());
}

TEST(ReplayCamera, missing_path_is_a_clear_error) {
  SteppedClock clock;
  ReplayCamera cam(replay_params("/nonexistent/followd/seq", 0.0, true), clock);
  EXPECT_EQ(cam.configure(), Status::kUnavailable);
  EXPECT_NE(cam.last_error().find("/nonexistent/followd/seq"), std::string::npos) << cam.last_error();
  EXPECT_EQ(cam.activate(), Status::kNotActive);
}

TEST(ReplayCamera, undecodable_image_is_a_clear_error_naming_the_file) {
  TempDir tmp;
  fs::create_directories(tmp.path() / "img");
  std::ofstream(tmp.path() / "img" / "0001.jpg") << "not a jpeg";
  SteppedClock clock;
  ReplayCamera cam(replay_params(tmp.path(), 0.0, true), clock);
  EXPECT_EQ(cam.configure(), Status::kUnavailable);
  EXPECT_NE(cam.last_error().find("0001.jpg"), std::string::npos) << cam.last_error();
}

TEST(ReplayCamera, gap_in_numbered_sequence_is_an_error) {
  TempDir tmp;
  write_otb_sequence(tmp.path(), 3);
  fs::remove(tmp.path() / "img" / "0002.jpg");
  SteppedClock clock;
  ReplayCamera cam(replay_params(tmp.path(), 0.0, true), clock);
  EXPECT_EQ(cam.configure(), Status::kUnavailable);
  EXPECT_NE(cam.last_error().find("frame 2 is missing"), std::string::npos) << cam.last_error();
}

TEST(ReplayCamera, garbage_video_file_is_a_clear_error) {
  TempDir tmp;
  std::ofstream(tmp.path() / "broken.mp4") << "definitely not a video container";
  SteppedClock clock;
  ReplayCamera cam(replay_params(tmp.path() / "broken.mp4", 0.0, true), clock);
  EXPECT_EQ(cam.configure(), Status::kUnavailable);
  EXPECT_NE(cam.last_error().find("broken.mp4"), std::string::npos) << cam.last_error();
}

TEST(ReplayCamera, shared_otb_sequence_plays_when_present) {
  const fs::path seq = fs::path(FOLLOWD_DATA_DIR) / "Crossing";
  if (!fs::exists(seq / "img")) GTEST_SKIP() << "no " << seq << " (../shared/data absent)";
  SteppedClock clock;
  ReplayCamera cam(replay_params(seq, 0.0, false), clock);
  ASSERT_EQ(cam.configure(), Status::kOk) << cam.last_error();
  EXPECT_EQ(cam.frame_count(), 120U);  // data/README: Crossing has 120 frames, 360x240
  ASSERT_EQ(cam.activate(), Status::kOk);
  auto f = cam.grab(0ms);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->image.cols, 360);
  EXPECT_EQ(f->image.rows, 240);
}
