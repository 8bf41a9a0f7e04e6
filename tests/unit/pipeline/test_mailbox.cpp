// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "core/mailbox.hpp"
#include "core/message.hpp"

namespace followd::core {
namespace {

TEST(Mailbox, empty_until_first_publish_then_new_then_same) {
  Mailbox<Measurement> box;
  Measurement m;
  EXPECT_EQ(box.read(m), MailboxRead::kEmpty);
  Measurement in;
  in.frame_seq = 7;
  in.box = {1, 2, 3, 4};
  box.publish(in);
  EXPECT_EQ(box.read(m), MailboxRead::kNew);
  EXPECT_EQ(m.frame_seq, 7u);
  EXPECT_EQ(m.box, (Box{1, 2, 3, 4}));
  m = {};
  EXPECT_EQ(box.read(m), MailboxRead::kSame);  // still delivers the value
  EXPECT_EQ(m.frame_seq, 7u);
}

TEST(Mailbox, reader_gets_only_the_latest_of_several_publications) {
  Mailbox<int> box;
  for (int i = 1; i <= 5; ++i) box.publish(i);
  int v = 0;
  EXPECT_EQ(box.read(v), MailboxRead::kNew);
  EXPECT_EQ(v, 5);
  EXPECT_EQ(box.publications(), 5u);
}

TEST(Mailbox, holds_non_trivial_values) {
  Mailbox<std::string> box;
  box.publish(std::string(100, 'x'));  // longer than the small-string buffer
  std::string out;
  EXPECT_EQ(box.read(out), MailboxRead::kNew);
  EXPECT_EQ(out, std::string(100, 'x'));
}

/// A value whose fields must agree: a torn read would break the relation.
struct Coupled {
  std::uint64_t seq = 0;
  std::uint64_t twice = 0;
  double as_double = 0.0;
  [[nodiscard]] bool consistent() const { return twice == 2 * seq && as_double == static_cast<double>(seq); }
};

// Under TSan (tsan preset) this also proves the hand-off is race-free.
TEST(MailboxThreads, concurrent_reads_are_never_torn_and_never_go_back) {
  constexpr std::uint64_t kWrites = 300'000;
  Mailbox<Coupled> box;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= kWrites; ++i) box.publish(Coupled{i, 2 * i, static_cast<double>(i)});
    done.store(true, std::memory_order_release);
  });
  std::uint64_t last = 0;
  std::uint64_t torn = 0;
  std::uint64_t backwards = 0;
  Coupled c;
  for (;;) {
    const bool finished = done.load(std::memory_order_acquire);
    if (box.read(c) != MailboxRead::kEmpty) {
      if (!c.consistent()) ++torn;
      if (c.seq < last) ++backwards;
      last = c.seq;
    }
    if (finished) break;
  }
  writer.join();
  ASSERT_NE(box.read(c), MailboxRead::kEmpty);
  EXPECT_EQ(c.seq, kWrites);  // after the writer finished, the latest is the last
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
}

}  // namespace
}  // namespace followd::core
