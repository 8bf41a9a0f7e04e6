// SPDX-License-Identifier: Apache-2.0
// `followd replay`: one JSON line per frame with the documented fields, and
// --deterministic runs that are byte-for-byte identical.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace fs = std::filesystem;

namespace {

/// 60 frames, 320x240: a textured box moving right 2 px/frame over noise
/// (box at x = 100 + 2k, y = 80, 40x80), as NAME/img/0001.jpg ...
fs::path make_clip(const fs::path& dir) {
  fs::create_directories(dir / "img");
  std::mt19937 rng(7);
  cv::Mat background(240, 320, CV_8UC3);
  cv::randu(background, 0, 60);
  cv::Mat texture(80, 40, CV_8UC3);
  cv::randu(texture, 100, 255);
  for (int k = 0; k < 60; ++k) {
    cv::Mat f = background.clone();
    texture.copyTo(f(cv::Rect(100 + 2 * k, 80, 40, 80)));
    cv::imwrite((dir / "img" / fmt::format("{:04d}.jpg", k + 1)).string(), f);
  }
  return dir;
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

int replay(const fs::path& clip, const fs::path& out, const std::string& extra) {
  const std::string cmd = fmt::format(
      "{} replay {} --init 100,80,40,80 --deterministic --out {} {} "
      "--log-level warn 2>{}.err",
      FOLLOWD_BINARY, clip.string(), out.string(), extra, out.string());
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

class Replay : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("followd-replay-" + std::to_string(::getpid()));
    clip_ = make_clip(dir_ / "clip");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_, clip_;
};

TEST_F(Replay, deterministic_runs_give_identical_output) {
  ASSERT_EQ(replay(clip_, dir_ / "a.jsonl", ""), 0);
  ASSERT_EQ(replay(clip_, dir_ / "b.jsonl", ""), 0);
  const auto a = lines_of(dir_ / "a.jsonl");
  const auto b = lines_of(dir_ / "b.jsonl");
  ASSERT_EQ(a.size(), 60u);  // one line per frame
  EXPECT_EQ(a, b);
}

TEST_F(Replay, each_line_has_stamp_state_box_confidence_twist_wheels_and_stop_reason) {
  ASSERT_EQ(replay(clip_, dir_ / "a.jsonl", ""), 0);
  const auto lines = lines_of(dir_ / "a.jsonl");
  ASSERT_EQ(lines.size(), 60u);
  std::uint64_t previous_frame = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto j = nlohmann::json::parse(lines[i]);
    for (const char* key : {"stamp_ns", "t_s", "frame", "state", "box", "confidence", "v", "w", "wheels",
                            "stop_reason", "latency_ms"}) {
      ASSERT_TRUE(j.contains(key)) << key << " missing in line " << i << ": " << lines[i];
    }
    if (i > 0) {
      EXPECT_GT(j["frame"].get<std::uint64_t>(), previous_frame);
    }
    previous_frame = j["frame"].get<std::uint64_t>();
    EXPECT_EQ(j["wheels"].size(), 2u);
  }
  // --init is applied on the first frame: following from there on, and the
  // box of a followed frame is a 4-vector. 30 FPS: frame k at k/30 s.
  const auto first = nlohmann::json::parse(lines.front());
  EXPECT_EQ(first["state"], "FOLLOW");
  EXPECT_EQ(first["box"].size(), 4u);
  const auto last = nlohmann::json::parse(lines.back());
  EXPECT_NEAR(last["t_s"].get<double>(), 59.0 / 30.0, 1e-6);
}

/// Mean absolute difference of the blue channel over a 10x10 patch at (x, y).
double blue_difference(const cv::Mat& a, const cv::Mat& b, int x, int y) {
  cv::Mat da, db, d;
  cv::extractChannel(a(cv::Rect(x, y, 10, 10)), da, 0);
  cv::extractChannel(b(cv::Rect(x, y, 10, 10)), db, 0);
  cv::absdiff(da, db, d);
  return cv::mean(d)[0];
}

TEST_F(Replay, realtime_video_has_a_frame_per_processed_frame_with_the_mask_drawn_around_the_box) {
  const fs::path video = dir_ / "rt.mp4";
  const std::string cmd = fmt::format(
      "{} replay {} --init 100,80,40,80 --realtime --fps 30 --video {} --summary {} --log-level warn 2>{}",
      FOLLOWD_BINARY, clip_.string(), video.string(), (dir_ / "rt.json").string(),
      (dir_ / "rt.err").string());
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << cmd;
  const auto summary = nlohmann::json::parse(std::ifstream(dir_ / "rt.json"));
  cv::VideoCapture cap(video.string());
  ASSERT_TRUE(cap.isOpened()) << video;
  const int frames = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_COUNT));
  // One video frame per frame the vision worker processed (none dropped on
  // the way to the writer on this short clip).
  EXPECT_EQ(summary["video_frames_dropped"].get<int>(), 0);
  EXPECT_EQ(frames, summary["frames_processed"].get<int>());
  // The first frame (the init, FOLLOW at once) against the clip's frame 1:
  // the box is at x 100..140, y 80..160; the tracker's sample window is 2.5x
  // the box around its centre (x 70..170, y 20..220), tinted by the mask
  // overlay (40 % of a colour map); far from it the frame is unchanged up to
  // the codec's noise.
  cv::Mat first;
  ASSERT_TRUE(cap.read(first));
  const cv::Mat raw = cv::imread((clip_ / "img" / "0001.jpg").string());
  ASSERT_EQ(first.size(), raw.size());
  EXPECT_GT(blue_difference(first, raw, 78, 110), 20.0) << "no mask overlay left of the box";
  EXPECT_LT(blue_difference(first, raw, 250, 200), 10.0) << "frame changed far from the target";
}

TEST_F(Replay, bad_init_box_is_refused_with_a_message) {
  const std::string cmd = fmt::format("{} replay {} --init 10,10,-4,20 --deterministic >{} 2>&1",
                                      FOLLOWD_BINARY, clip_.string(), (dir_ / "err.txt").string());
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_NE(WEXITSTATUS(rc), 0);
  std::ifstream in(dir_ / "err.txt");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("--init"), std::string::npos) << ss.str();
}

}  // namespace
