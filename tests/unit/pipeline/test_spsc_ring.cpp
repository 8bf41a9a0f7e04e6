// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/spsc_ring.hpp"

namespace followd::core {
namespace {

/// Counts live instances so the tests can see every element destroyed once.
struct Tracked {
  static inline std::atomic<int> live{0};
  std::uint64_t seq = 0;
  std::vector<std::uint64_t> payload;  // heap-owning, like a cv::Mat
  Tracked() noexcept { ++live; }
  explicit Tracked(std::uint64_t s) : seq(s), payload(8, s * 7 + 1) { ++live; }
  Tracked(Tracked&& o) noexcept : seq(o.seq), payload(std::move(o.payload)) { ++live; }
  Tracked& operator=(Tracked&& o) noexcept {
    seq = o.seq;
    payload = std::move(o.payload);
    return *this;
  }
  Tracked(const Tracked&) = delete;
  Tracked& operator=(const Tracked&) = delete;
  ~Tracked() { --live; }
  [[nodiscard]] bool intact() const {
    if (payload.size() != 8) return false;
    for (auto v : payload)
      if (v != seq * 7 + 1) return false;
    return true;
  }
};

TEST(SpscRing, pops_in_fifo_order_until_empty) {
  SpscRing<int, 4> ring;
  EXPECT_TRUE(ring.empty());
  for (int i = 1; i <= 3; ++i) EXPECT_EQ(ring.push(int{i}), PushResult::kStored);
  EXPECT_EQ(ring.size(), 3u);
  int v = 0;
  for (int i = 1; i <= 3; ++i) {
    ASSERT_TRUE(ring.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(ring.try_pop(v));
  EXPECT_EQ(ring.dropped(), 0u);
}

TEST(SpscRing, full_ring_drops_the_oldest_and_keeps_the_newest) {
  SpscRing<int, 4> ring;
  // 6 pushes into 4 slots: 1 and 2 are dropped, 3..6 remain in order.
  for (int i = 1; i <= 4; ++i) EXPECT_EQ(ring.push(int{i}), PushResult::kStored);
  EXPECT_EQ(ring.push(5), PushResult::kDroppedOldest);
  EXPECT_EQ(ring.push(6), PushResult::kDroppedOldest);
  EXPECT_EQ(ring.dropped(), 2u);
  int v = 0;
  for (int expect = 3; expect <= 6; ++expect) {
    ASSERT_TRUE(ring.try_pop(v));
    EXPECT_EQ(v, expect);
  }
  EXPECT_FALSE(ring.try_pop(v));
}

TEST(SpscRing, pop_newest_takes_the_latest_and_reports_what_it_passed_over) {
  SpscRing<int, 8> ring;
  int out = -1;
  EXPECT_EQ(ring.try_pop_newest(out), 0u);
  EXPECT_EQ(out, -1);  // untouched when empty
  for (int i = 1; i <= 3; ++i) ASSERT_EQ(ring.push(int{i}), PushResult::kStored);
  // Three queued: the newest (3) comes out, the two older are gone.
  EXPECT_EQ(ring.try_pop_newest(out), 3u);
  EXPECT_EQ(out, 3);
  EXPECT_TRUE(ring.empty());
  ASSERT_EQ(ring.push(4), PushResult::kStored);
  EXPECT_EQ(ring.try_pop_newest(out), 1u);
  EXPECT_EQ(out, 4);
}

TEST(SpscRing, every_element_is_destroyed_exactly_once) {
  const int before = Tracked::live.load();
  {
    SpscRing<Tracked, 4> ring;  // 4 default slots alive
    for (std::uint64_t i = 0; i < 10; ++i) (void)ring.push(Tracked{i});
    Tracked out;
    ASSERT_TRUE(ring.try_pop(out));
    EXPECT_EQ(out.seq, 6u);  // 10 pushed into 4 slots: 0..5 dropped
    EXPECT_TRUE(out.intact());
    // The ring's slots plus `out` are the only live objects.
    EXPECT_EQ(Tracked::live.load() - before, 4 + 1);
  }
  EXPECT_EQ(Tracked::live.load(), before);
}

TEST(SpscRing, wraps_around_many_times) {
  SpscRing<std::uint64_t, 8> ring;
  std::uint64_t next_in = 0;
  std::uint64_t next_out = 0;
  std::uint64_t v = 0;
  // Bursts of 0..8 pushes (never more than the capacity), then drain: the
  // indices wrap thousands of times and nothing is dropped or reordered.
  for (std::uint64_t round = 0; round < 3000; ++round) {
    for (std::uint64_t k = 0; k < round % 9; ++k)
      ASSERT_EQ(ring.push(std::uint64_t{next_in++}), PushResult::kStored);
    while (ring.try_pop(v)) ASSERT_EQ(v, next_out++);
  }
  EXPECT_EQ(next_out, next_in);
  EXPECT_EQ(ring.dropped(), 0u);
}

// Fuzz: random bursts on both sides, run under TSan by the tsan preset. The
// consumer must see strictly increasing sequence numbers with intact
// payloads, and received + dropped + left over must equal pushed.
TEST(SpscRingThreads, concurrent_fuzz_loses_nothing_but_counted_drops) {
  constexpr std::uint64_t kPushes = 200'000;
  SpscRing<Tracked, 8> ring;
  std::atomic<bool> done{false};
  std::uint64_t received = 0;
  bool ordered = true;
  bool intact = true;
  std::thread consumer([&] {
    std::mt19937 rng(2);
    std::int64_t last = -1;
    Tracked t;
    for (;;) {
      const bool finished = done.load(std::memory_order_acquire);
      bool got = false;
      for (unsigned burst = rng() % 16; burst > 0 && ring.try_pop(t); --burst) {
        got = true;
        ++received;
        if (static_cast<std::int64_t>(t.seq) <= last) ordered = false;
        if (!t.intact()) intact = false;
        last = static_cast<std::int64_t>(t.seq);
      }
      if (finished && !got && ring.empty()) break;
      if (rng() % 4 == 0) std::this_thread::yield();
    }
  });
  std::mt19937 rng(1);
  for (std::uint64_t i = 0; i < kPushes; ++i) {
    (void)ring.push(Tracked{i});
    if (rng() % 64 == 0) std::this_thread::yield();
  }
  done.store(true, std::memory_order_release);
  consumer.join();
  EXPECT_TRUE(ordered);
  EXPECT_TRUE(intact);
  EXPECT_EQ(received + ring.dropped(), kPushes);
}

}  // namespace
}  // namespace followd::core
