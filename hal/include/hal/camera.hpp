// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstdint>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "core/time.hpp"
#include "hal/lifecycle.hpp"

namespace followd::hal {

struct Frame {
  cv::Mat image;            ///< BGR8
  core::Timestamp stamp{};  ///< capture time (kernel timestamp where available)
  std::uint64_t seq = 0;    ///< capture sequence number
};

class Camera : public Lifecycle {
 public:
  /// Blocks up to `timeout` for the newest frame (older queued frames are
  /// dropped and counted). Returns nullopt on timeout or device loss.
  virtual std::optional<Frame> grab(core::Duration timeout) = 0;
  /// Frames dropped because a newer one was available.
  [[nodiscard]] virtual std::uint64_t dropped_frames() const = 0;
  /// True when a finite source (a replayed clip) has delivered its last frame.
  [[nodiscard]] virtual bool end_of_stream() const { return false; }
  /// Human-readable reason of the last failure (file, device, errno), or "".
  /// Not real-time safe (copies a string).
  [[nodiscard]] virtual std::string last_error() const { return {}; }
};

}  // namespace followd::hal
