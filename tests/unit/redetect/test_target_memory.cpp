// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cstdint>

#include "fakes.hpp"
#include "redetect/target_memory.hpp"

namespace followd::redetect {
namespace {

/// Records which slot was stored at which frame, and which was frozen.
class RecordingAppearance final : public Appearance {
 public:
  std::array<double, kSlots + 1> stored_h{};
  std::size_t frozen = 99;
  void store(std::size_t slot, const cv::Mat&, const core::Box& box) override {
    stored_h.at(slot) = box.h_px;
  }
  void freeze(std::size_t slot) override { frozen = slot; }
  [[nodiscard]] Probe probe(const cv::Mat&, core::Point2, double) const override { return {}; }
  [[nodiscard]] Probe probe_snapshot(std::size_t, const cv::Mat&, core::Point2, double) const override {
    return {};
  }
  bool resume(const cv::Mat&, const core::Box&) override { return true; }
};

// The box height encodes the frame number so the frozen snapshot is readable.
core::Box box_of_frame(int frame) { return {0, 0, 10, static_cast<double>(frame)}; }

/// A memory on the given snapshot schedule that has seen confident frames 1..last.
struct AfterConfidentRun {
  RecordingAppearance appearance;
  TargetMemory memory;
  AfterConfidentRun(std::int64_t snapshot_every, std::int64_t freeze_lag, int last)
      : memory(MemoryParams{snapshot_every, freeze_lag}, appearance) {
    for (int f = 1; f <= last; ++f) memory.observe(cv::Mat(), box_of_frame(f), true);
  }
};

TEST(TargetMemory, freezes_a_snapshot_from_before_the_confidence_dropped) {
  // Confident frames 1..20: snapshots at frames 1, 6, 11, 16 (every 5th of the run).
  AfterConfidentRun run(/*snapshot_every=*/5, /*freeze_lag=*/0, 20);
  TargetMemory& m = run.memory;
  // Drift: frames 21..23 are not confident and must not enter the memory.
  for (int f = 21; f <= 23; ++f) m.observe(cv::Mat(), box_of_frame(f), false);
  ASSERT_TRUE(m.freeze());
  EXPECT_EQ(m.snapshots(), 4U);
  ASSERT_TRUE(m.frozen_box().has_value());
  EXPECT_DOUBLE_EQ(m.frozen_box()->h_px, 16.0);
  EXPECT_EQ(run.appearance.frozen, 3U);
}

TEST(TargetMemory, freeze_lag_skips_the_newest_snapshots) {
  AfterConfidentRun run(/*snapshot_every=*/5, /*freeze_lag=*/2, 20);
  ASSERT_TRUE(run.memory.freeze());
  // Newest is frame 16; two back is frame 6.
  EXPECT_DOUBLE_EQ(run.memory.frozen_box()->h_px, 6.0);
}

TEST(TargetMemory, ring_keeps_only_the_newest_snapshots) {
  AfterConfidentRun run(/*snapshot_every=*/1, /*freeze_lag=*/7, 20);
  ASSERT_TRUE(run.memory.freeze());
  // Ring of 8 holds frames 13..20; lag 7 from frame 20 is frame 13.
  EXPECT_EQ(run.memory.snapshots(), 8U);
  EXPECT_DOUBLE_EQ(run.memory.frozen_box()->h_px, 13.0);
}

TEST(TargetMemory, without_a_confident_frame_nothing_can_be_frozen) {
  RecordingAppearance a;
  TargetMemory m(MemoryParams{}, a);
  m.observe(cv::Mat(), box_of_frame(1), false);
  EXPECT_FALSE(m.freeze());
  EXPECT_FALSE(m.frozen_box().has_value());
}

TEST(TargetMemory, snapshot_kept_at_a_confirmation_outlives_the_ring) {
  // Snapshot every frame, the ring of 8. The person detector confirmed the
  // box at frame 10 (newest snapshot: frame 10); frames 11..100 (the box on
  // background, still confident) overwrite the ring many times, all but the
  // kept slot.
  AfterConfidentRun run(/*snapshot_every=*/1, /*freeze_lag=*/2, 10);
  TargetMemory& m = run.memory;
  m.confirm();
  for (int f = 11; f <= 100; ++f) m.observe(cv::Mat(), box_of_frame(f), true);
  ASSERT_TRUE(m.freeze_confirmed());
  EXPECT_DOUBLE_EQ(m.frozen_box()->h_px, 10.0);
  // The ordinary freeze still counts back from the newest: the 7 rotating
  // slots hold 94..100, lag 2 from 100 is 98 (the kept 10 is older).
  ASSERT_TRUE(m.freeze());
  EXPECT_DOUBLE_EQ(m.frozen_box()->h_px, 98.0);
  EXPECT_EQ(m.snapshots(), 8U);
}

TEST(TargetMemory, a_later_confirmation_moves_the_kept_snapshot_and_none_freezes_as_usual) {
  AfterConfidentRun run(/*snapshot_every=*/1, /*freeze_lag=*/2, 10);
  TargetMemory& m = run.memory;
  ASSERT_TRUE(m.freeze_confirmed());  // never confirmed: as freeze(), 10 - 2
  EXPECT_DOUBLE_EQ(m.frozen_box()->h_px, 8.0);
  m.confirm();
  for (int f = 11; f <= 30; ++f) m.observe(cv::Mat(), box_of_frame(f), true);
  m.confirm();  // at 30
  for (int f = 31; f <= 60; ++f) m.observe(cv::Mat(), box_of_frame(f), true);
  ASSERT_TRUE(m.freeze_confirmed());
  EXPECT_DOUBLE_EQ(m.frozen_box()->h_px, 30.0);
}

}  // namespace
}  // namespace followd::redetect
