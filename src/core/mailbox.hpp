// SPDX-License-Identifier: Apache-2.0
#pragma once
// Latest-value mailbox between one writer thread and one reader thread: a
// triple buffer. The writer never waits, the reader never waits, and the
// reader always gets the most recent complete value (intermediate values are
// skipped on purpose: the servo wants the newest measurement, not a queue).
// No data races by construction (each buffer is owned by exactly one side at
// a time; ownership moves through one atomic exchange), so it is TSan-clean
// and works for any copyable T, not only trivially copyable ones.
//
//   core::Mailbox<core::Measurement> box;          // shared by two threads
//   box.publish(m);                                // writer (fl-vision)
//   core::Measurement latest;
//   switch (box.read(latest)) {                    // reader (fl-servo)
//     case core::MailboxRead::kNew:   ...          // newer than the last read
//     case core::MailboxRead::kSame:  ...          // unchanged since last read
//     case core::MailboxRead::kEmpty: ...          // nothing ever published
//   }
//
// Real-time safe when T's copy assignment is (no allocation for the POD
// messages of core/message.hpp).
#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

#include "core/spsc_ring.hpp"  // kCacheLine

namespace followd::core {

enum class [[nodiscard]] MailboxRead : std::uint8_t{kEmpty, kSame, kNew};

template <class T>
class Mailbox {
  static_assert(std::is_copy_assignable_v<T>, "values are copied in and out");
  static_assert(std::is_default_constructible_v<T>, "buffers are pre-built: T needs a default");

 public:
  Mailbox() = default;
  Mailbox(const Mailbox&) = delete;
  Mailbox& operator=(const Mailbox&) = delete;

  /// Writer only. Makes `value` the latest.
  void publish(const T& value) noexcept {
    buffers_[back_].value = value;
    const std::uint8_t old =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = static_cast<std::uint8_t>(old & kIndex);
    publications_.fetch_add(1, std::memory_order_relaxed);
  }

  /// Reader only. Copies the latest value into `out` (unless kEmpty).
  MailboxRead read(T& out) noexcept {
    MailboxRead result = MailboxRead::kSame;
    if ((middle_.load(std::memory_order_relaxed) & kFresh) != 0) {
      const std::uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
      front_ = static_cast<std::uint8_t>(old & kIndex);
      has_value_ = true;
      result = MailboxRead::kNew;
    }
    if (!has_value_) return MailboxRead::kEmpty;
    out = buffers_[front_].value;
    return result;
  }

  /// Any thread: how many values were published so far.
  [[nodiscard]] std::uint64_t publications() const noexcept {
    return publications_.load(std::memory_order_relaxed);
  }

 private:
  static constexpr std::uint8_t kIndex = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;
  struct alignas(kCacheLine) Buffer {
    T value{};
  };

  std::array<Buffer, 3> buffers_{};
  alignas(kCacheLine) std::atomic<std::uint8_t> middle_{1};  ///< index | kFresh
  alignas(kCacheLine) std::uint8_t back_ = 0;                ///< writer-owned buffer
  alignas(kCacheLine) std::uint8_t front_ = 2;               ///< reader-owned buffer
  bool has_value_ = false;                                   ///< reader-owned
  alignas(kCacheLine) std::atomic<std::uint64_t> publications_{0};
};

}  // namespace followd::core
