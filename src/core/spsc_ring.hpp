// SPDX-License-Identifier: Apache-2.0
#pragma once
// Bounded single-producer single-consumer ring that never blocks the producer:
// when full, push() drops the OLDEST element (a live camera wants the newest
// frame, not a backlog). Shape after rigtorp/SPSCQueue (cache-line separated
// indices, power-of-two capacity, [[nodiscard]] try-API), with per-slot
// sequence numbers (Vyukov) so the producer can safely take the oldest element
// away from under a consumer that is popping at the same moment:
//
//   core::SpscRing<hal::Frame, 4> ring;          // shared by two threads
//   // producer thread (fl-capture)
//   if (ring.push(std::move(frame)) == core::PushResult::kDroppedOldest) ...;
//   // consumer thread (fl-vision)
//   hal::Frame f;
//   if (ring.try_pop(f)) process(f);
//   ring.dropped();                              // any thread: total dropped
//
// Real-time safe on both sides: no allocation, no locks. The producer may
// spin for the duration of one element move when the consumer is reading the
// very slot it wants to reuse (bounded by the consumer's move, not by work).
// Elements are moved in and out; the moved-from slot keeps a moved-from T,
// which for cv::Mat / std::vector holds no memory.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <utility>

namespace followd::core {

/// Size used to keep the two sides' indices on separate cache lines.
inline constexpr std::size_t kCacheLine = 64;

enum class [[nodiscard]] PushResult : std::uint8_t{
    kStored,         ///< stored, nothing lost
    kDroppedOldest,  ///< stored, and the oldest unread element was discarded
};

template <class T, std::size_t Capacity>
class SpscRing {
  static_assert(Capacity >= 2, "a ring needs at least two slots");
  static_assert((Capacity & (Capacity - 1)) == 0, "capacity must be a power of two");
  // push()/try_pop() are noexcept: a throwing move would terminate. cv::Mat's
  // move is not declared noexcept but does not throw, so only require a move.
  static_assert(std::is_move_assignable_v<T>, "elements are moved in and out");
  static_assert(std::is_default_constructible_v<T>, "slots are pre-built: T needs a default");

 public:
  SpscRing() noexcept {
    for (std::size_t i = 0; i < Capacity; ++i) slots_[i].seq.store(i, std::memory_order_relaxed);
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  static constexpr std::size_t capacity() noexcept { return Capacity; }

  /// Producer only. Stores `value`; when the ring is full the oldest unread
  /// element is discarded (destroyed on the producer's thread) and counted.
  PushResult push(T&& value) noexcept {
    const std::size_t pos = tail_.load(std::memory_order_relaxed);
    Slot& slot = slots_[pos & kMask];
    PushResult result = PushResult::kStored;
    while (slot.seq.load(std::memory_order_acquire) != pos) {
      // The slot still holds element pos - Capacity. If nobody has claimed it
      // yet, take it away ourselves (drop-oldest); if the consumer has, it is
      // mid-move and will release the slot in a moment.
      if (head_.load(std::memory_order_acquire) + Capacity <= pos) {
        T discarded;
        if (try_pop(discarded)) {
          dropped_.fetch_add(1, std::memory_order_relaxed);
          result = PushResult::kDroppedOldest;
        }
      }
    }
    slot.value = std::move(value);
    slot.seq.store(pos + 1, std::memory_order_release);
    tail_.store(pos + 1, std::memory_order_release);
    return result;
  }

  /// Consumer (and, internally, the dropping producer). Moves the oldest
  /// element into `out`; false when empty.
  [[nodiscard]] bool try_pop(T& out) noexcept {
    std::size_t pos = head_.load(std::memory_order_relaxed);
    Slot* slot = nullptr;
    for (;;) {
      slot = &slots_[pos & kMask];
      const std::size_t seq = slot->seq.load(std::memory_order_acquire);
      const auto diff = static_cast<std::ptrdiff_t>(seq - (pos + 1));
      if (diff == 0) {
        if (head_.compare_exchange_weak(pos, pos + 1, std::memory_order_acq_rel, std::memory_order_relaxed))
          break;
      } else if (diff < 0) {
        return false;  // slot not written yet: empty
      } else {
        pos = head_.load(std::memory_order_relaxed);  // lost a race; retry
      }
    }
    out = std::move(slot->value);
    slot->seq.store(pos + Capacity, std::memory_order_release);
    return true;
  }

  /// Consumer: pops everything queued, leaving the newest in `out`. Returns
  /// how many elements were popped (0: empty, `out` untouched), so the
  /// caller can count the n - 1 it passed over. For consumers that only
  /// want the latest element (a vision worker behind a camera).
  [[nodiscard]] std::size_t try_pop_newest(T& out) noexcept {
    std::size_t n = 0;
    while (try_pop(out)) ++n;
    return n;
  }

  /// Approximate count of unread elements (exact when both sides are idle).
  [[nodiscard]] std::size_t size() const noexcept {
    const std::size_t tail = tail_.load(std::memory_order_acquire);
    const std::size_t head = head_.load(std::memory_order_acquire);
    return tail >= head ? tail - head : 0;
  }
  [[nodiscard]] bool empty() const noexcept { return size() == 0; }
  /// Elements discarded by push() since construction.
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  static constexpr std::size_t kMask = Capacity - 1;
  struct alignas(kCacheLine) Slot {
    std::atomic<std::size_t> seq{0};
    T value{};
  };

  alignas(kCacheLine) std::atomic<std::size_t> head_{0};  ///< next element to read
  alignas(kCacheLine) std::atomic<std::size_t> tail_{0};  ///< next element to write
  alignas(kCacheLine) std::atomic<std::uint64_t> dropped_{0};
  Slot slots_[Capacity];
};

}  // namespace followd::core
