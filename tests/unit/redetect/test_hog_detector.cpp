// SPDX-License-Identifier: Apache-2.0
// The HOG people detector on real PETS09-S2L1 frames (vtest.avi from
// Debian's opencv-doc, boxes from MOT15 gt.txt); skipped when either is absent.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/videoio.hpp>

#include "redetect/detector.hpp"

namespace followd::redetect {
namespace {

const std::string kVideo = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
const std::string kGt = std::string(FOLLOWD_DATA_DIR) + "/_pedestrian_videos/MOT15-PETS09-S2L1/gt.txt";

std::vector<core::Box> people_in_frame(int mot_frame) {
  std::vector<core::Box> out;
  std::ifstream in(kGt);
  std::string line;
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ls(line);
    int f = 0, id = 0;
    double x = 0, y = 0, w = 0, h = 0, conf = 0;
    if (ls >> f >> id >> x >> y >> w >> h >> conf && f == mot_frame && conf > 0)
      out.push_back({x - 1, y - 1, w, h});
  }
  return out;
}

cv::Mat video_frame(int index) {
  cv::VideoCapture cap(kVideo);
  cv::Mat frame;
  for (int i = 0; i <= index && cap.read(frame); ++i) {
  }
  return frame;
}

TEST(HogPeopleDetector, finds_most_pets_walkers_in_a_region_of_known_size) {
  if (!std::filesystem::exists(kVideo) || !std::filesystem::exists(kGt))
    GTEST_SKIP() << "needs " << kVideo << " (opencv-doc) and " << kGt;
  constexpr int kMotFrame = 200;  // video frame 199
  const cv::Mat frame = video_frame(kMotFrame - 1);
  ASSERT_FALSE(frame.empty());
  const auto people = people_in_frame(kMotFrame);
  ASSERT_GE(people.size(), 4U);
  HogPeopleDetector hog(DetectorParams{});
  std::vector<Detection> found;
  std::size_t hits = 0;
  for (const auto& p : people) {
    const auto c = p.center();
    const double side = 3.0 * p.h_px;  // the re-detector's gate at loss
    hog.detect(frame,
               {cv::Rect(static_cast<int>(c.x_px - side / 2), static_cast<int>(c.y_px - side / 2),
                         static_cast<int>(side), static_cast<int>(side)),
                p.h_px},
               found);
    for (const auto& d : found)
      if (core::iou(d.box, p) >= 0.5) {
        ++hits;
        break;
      }
  }
  // followd-detect-eval --mode region measures target recall 0.79 over the
  // video; a single frame must reach at least half.
  EXPECT_GE(2 * hits, people.size()) << hits << " of " << people.size();
}

TEST(HogPeopleDetector, known_person_size_sets_magnification_and_levels) {
  DetectorParams p;  // window_person_px 96, scale_step 1.1, max_levels 12
  HogPeopleDetector hog(p, 1.6);
  // Smallest expected person 160/1.6 = 100 px must fill the 96 px window:
  // resize 0.96; heights up to 1.6^2 = 2.56x that need ceil(ln 2.56 / ln 1.1) + 1 = 11 levels.
  const auto known = hog.plan({cv::Rect(), 160.0});
  EXPECT_NEAR(known.resize, 0.96, 1e-9);
  EXPECT_EQ(known.levels, 11);
  const auto unknown = hog.plan({cv::Rect(), 0.0});
  EXPECT_DOUBLE_EQ(unknown.resize, p.upscale);
  EXPECT_EQ(unknown.levels, 12);
}

TEST(HogPeopleDetector, a_region_size_ratio_replaces_the_detectors_own_range) {
  DetectorParams p;
  HogPeopleDetector hog(p, 1.6);
  // The search's range 2.5: the smallest expected person 160/2.5 = 64 px
  // fills the window: resize 1.5; its 2.5^2 span would need 21 levels, cut to max_levels.
  const auto wide = hog.plan({cv::Rect(), 160.0, 2.5});
  EXPECT_NEAR(wide.resize, 1.5, 1e-9);
  EXPECT_EQ(wide.levels, 12);
  // 0: the detector's own 1.6 (the presence check's).
  const auto own = hog.plan({cv::Rect(), 160.0, 0.0});
  EXPECT_NEAR(own.resize, 0.96, 1e-9);
  EXPECT_EQ(own.levels, 11);
}

TEST(HogPeopleDetector, walkers_half_the_expected_height_are_found_only_in_a_wide_range) {
  if (!std::filesystem::exists(kVideo) || !std::filesystem::exists(kGt))
    GTEST_SKIP() << "needs " << kVideo << " (opencv-doc) and " << kGt;
  // The re-detector expects the memory's height; a person who walked away
  // since is smaller. Told 2.2x each walker's height, HOG's pyramid with the
  // detector's own range (the smallest 2.2 / 1.6 = 1.4x) has no level where
  // they fill the window; with the search's range 2.5 it does.
  constexpr int kMotFrame = 200;
  const cv::Mat frame = video_frame(kMotFrame - 1);
  ASSERT_FALSE(frame.empty());
  const auto people = people_in_frame(kMotFrame);
  ASSERT_GE(people.size(), 4U);
  HogPeopleDetector hog(DetectorParams{}, 1.6);
  const auto found_with = [&](double size_ratio) {
    std::vector<Detection> found;
    std::size_t hits = 0;
    for (const auto& p : people) {
      const auto c = p.center();
      const double side = 3.0 * p.h_px;
      hog.detect(frame,
                 {cv::Rect(static_cast<int>(c.x_px - side / 2), static_cast<int>(c.y_px - side / 2),
                           static_cast<int>(side), static_cast<int>(side)),
                  2.2 * p.h_px, size_ratio},
                 found);
      for (const auto& d : found)
        if (core::iou(d.box, p) >= 0.5) {
          ++hits;
          break;
        }
    }
    return hits;
  };
  const std::size_t wide = found_with(2.5);
  const std::size_t narrow = found_with(0.0);
  EXPECT_GE(2 * wide, people.size()) << wide << " of " << people.size();
  EXPECT_LT(narrow, wide);
}

TEST(HogPeopleDetector, the_same_frame_gives_the_same_people_strongest_first) {
  if (!std::filesystem::exists(kVideo)) GTEST_SKIP() << "needs " << kVideo << " (opencv-doc)";
  // Unsorted, OpenCV's parallel pyramid scan returned this frame's six people
  // in a different order in 9 of 29 calls (measured on this machine).
  const cv::Mat frame = video_frame(49);
  ASSERT_FALSE(frame.empty());
  HogPeopleDetector hog(DetectorParams{});
  const SearchRegion whole{cv::Rect(0, 0, frame.cols, frame.rows), 0.0};
  std::vector<Detection> first, again;
  hog.detect(frame, whole, first);
  ASSERT_GE(first.size(), 3U) << "too few people found to see an order";
  for (std::size_t i = 1; i < first.size(); ++i) EXPECT_GE(first[i - 1].score, first[i].score) << i;
  for (int call = 0; call < 12; ++call) {
    hog.detect(frame, whole, again);
    ASSERT_EQ(again.size(), first.size()) << "call " << call;
    for (std::size_t i = 0; i < first.size(); ++i) {
      EXPECT_EQ(again[i].score, first[i].score) << "call " << call << " person " << i;
      EXPECT_EQ(again[i].box.x_px, first[i].box.x_px) << "call " << call << " person " << i;
      EXPECT_EQ(again[i].box.y_px, first[i].box.y_px) << "call " << call << " person " << i;
    }
  }
}

}  // namespace
}  // namespace followd::redetect
