// SPDX-License-Identifier: Apache-2.0
#pragma once
// The control interface: JSON lines over a Unix stream socket. One request
// per line, one reply per line:
//
//   {"cmd":"start"}                          -> acquire the person nearest the centre
//   {"cmd":"start","box":[x,y,w,h]}          -> follow this box (image pixels, 0-based)
//   {"cmd":"stop"}  {"cmd":"clear-estop"}  {"cmd":"status"}
//   reply: {"ok":true, ...} or {"ok":false,"error":"why"}  (a refused request changes nothing)
//
//   app::ControlServer server(path);          // binds, listens (throws with the path on failure)
//   server.poll_once(timeout, [&](const app::Request& r) { return handle(r); });
//
// Not real-time: runs on the main thread with the watchdog and the logger.
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/pipeline.hpp"
#include "guider/state.hpp"

namespace followd::app {

struct Request {
  enum class Kind { kCommand, kStatus } kind = Kind::kStatus;
  guider::Command command{};  ///< kCommand
};

/// Parses one request line; nullopt with `error` set when malformed.
[[nodiscard]] std::optional<Request> parse_request(std::string_view line, std::string& error);

/// The `status` reply body (state, box, confidence, rates, latencies, counters).
struct Rates {
  double frames_hz = 0.0;  ///< processed frames per second (last status interval)
  double servo_hz = 0.0;
  double range_hz = 0.0;
};
[[nodiscard]] nlohmann::json status_json(const PipelineStatus& s, const Rates& rates);

/// Turns a request into its reply (shared by the socket server and tests).
using RequestHandler = std::function<nlohmann::json(const Request&)>;

class ControlServer {
 public:
  /// Creates the socket at `path` (an old socket file there is replaced).
  /// Throws std::runtime_error naming the path and errno on failure.
  explicit ControlServer(std::string path);
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  /// The listening socket, for the caller's poll set.
  [[nodiscard]] int fd() const noexcept { return listen_fd_; }
  /// Accepts, reads and answers whatever is ready, waiting at most
  /// `timeout_ms` (also for `extra_fd`, e.g. a signalfd: returns true when
  /// that one became readable).
  bool poll_once(int timeout_ms, const RequestHandler& handle, int extra_fd = -1);

 private:
  struct Client {
    int fd = -1;
    std::string in;
  };
  void serve(Client& c, const RequestHandler& handle);

  std::string path_;
  int listen_fd_ = -1;
  std::vector<Client> clients_;
};

/// Client side (followctl, tests): sends one request line, returns the reply
/// line. Throws std::runtime_error when the daemon cannot be reached.
[[nodiscard]] std::string control_request(const std::string& socket_path, const std::string& line,
                                          int timeout_ms = 2000);

}  // namespace followd::app
