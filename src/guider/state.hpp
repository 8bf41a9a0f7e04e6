// SPDX-License-Identifier: Apache-2.0
#pragma once
// The follow state machine's vocabulary: states, operator commands, and the
// transition record every change leaves behind (with its reason).
//
//   IDLE --start(box)--> FOLLOW <--re-detected-- LOST --hold--> SEARCH --timeout--> STOPPED
//   IDLE --start()----> ACQUIRE --confirmed--> FOLLOW --lost--> LOST
//   any --stop--> STOPPED --start--> ...        any --safety stop--> E-STOP (latched)
//   E-STOP --clear-estop--> STOPPED
#include <cstdint>
#include <string_view>

#include "core/geometry.hpp"
#include "core/time.hpp"

namespace followd::guider {

enum class State : std::uint8_t { kIdle, kAcquire, kFollow, kLost, kSearch, kStopped, kEstop };

[[nodiscard]] constexpr std::string_view to_string(State s) noexcept {
  switch (s) {
    case State::kIdle:
      return "IDLE";
    case State::kAcquire:
      return "ACQUIRE";
    case State::kFollow:
      return "FOLLOW";
    case State::kLost:
      return "LOST";
    case State::kSearch:
      return "SEARCH";
    case State::kStopped:
      return "STOPPED";
    case State::kEstop:
      return "E-STOP";
  }
  return "?";
}

enum class CommandKind : std::uint8_t { kStart, kStop, kClearEstop };

/// An operator command (control socket, replay --init, the simulator).
/// Trivially copyable so it crosses threads in a core::SpscRing.
struct Command {
  CommandKind kind = CommandKind::kStop;
  bool has_box = false;  ///< kStart: follow `box` instead of acquiring a person
  core::Box box{};       ///< image pixels, 0-based top-left
};

/// Why a command was refused (nullptr: accepted).
using Refusal = const char*;

struct Transition {
  core::Timestamp stamp{};  ///< capture time of the frame that caused it
  std::uint64_t frame_seq = 0;
  State from = State::kIdle;
  State to = State::kIdle;
  const char* reason = "";  ///< static text, e.g. "search timeout: target not re-detected"
};

}  // namespace followd::guider
