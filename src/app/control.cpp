// SPDX-License-Identifier: Apache-2.0
#include "app/control.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace followd::app {
namespace {

constexpr std::size_t kMaxLine = 4096;
constexpr std::size_t kMaxClients = 16;

sockaddr_un address(const std::string& path) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  if (path.size() >= sizeof a.sun_path)
    throw std::runtime_error(fmt::format("control socket path too long: {}", path));
  std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
  return a;
}

std::string errno_text() { return std::strerror(errno); }

void write_all(int fd, std::string_view s) {
  while (!s.empty()) {
    const ssize_t n = ::send(fd, s.data(), s.size(), MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // client gone; it will be dropped on its next read
    s.remove_prefix(static_cast<std::size_t>(n));
  }
}

nlohmann::json box_json(const core::Box& b) { return {b.x_px, b.y_px, b.w_px, b.h_px}; }

}  // namespace

std::optional<Request> parse_request(std::string_view line, std::string& error) {
  nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    error = "request is not a JSON object";
    return std::nullopt;
  }
  const auto cmd = j.find("cmd");
  if (cmd == j.end() || !cmd->is_string()) {
    error = "request needs \"cmd\": one of start, stop, clear-estop, status";
    return std::nullopt;
  }
  const std::string name = cmd->get<std::string>();
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() != "cmd" && !(name == "start" && it.key() == "box")) {
      error = fmt::format("unknown field \"{}\" for {}", it.key(), name);
      return std::nullopt;
    }
  }
  Request r;
  if (name == "status") return r;
  r.kind = Request::Kind::kCommand;
  if (name == "stop") {
    r.command.kind = guider::CommandKind::kStop;
  } else if (name == "clear-estop") {
    r.command.kind = guider::CommandKind::kClearEstop;
  } else if (name == "start") {
    r.command.kind = guider::CommandKind::kStart;
    if (const auto box = j.find("box"); box != j.end()) {
      if (!box->is_array() || box->size() != 4) {
        error = "start: \"box\" must be [x, y, w, h] in pixels";
        return std::nullopt;
      }
      double v[4];
      for (std::size_t i = 0; i < 4; ++i) {
        if (!(*box)[i].is_number()) {
          error = "start: \"box\" values must be numbers";
          return std::nullopt;
        }
        v[i] = (*box)[i].get<double>();
      }
      r.command.has_box = true;
      r.command.box = {v[0], v[1], v[2], v[3]};
      if (!r.command.box.valid()) {
        error = "start: \"box\" needs a positive width and height";
        return std::nullopt;
      }
    }
  } else {
    error = fmt::format("unknown cmd \"{}\": one of start, stop, clear-estop, status", name);
    return std::nullopt;
  }
  return r;
}

nlohmann::json status_json(const PipelineStatus& s, const Rates& rates) {
  const auto ms = [](double v) { return std::round(v * 1000.0) / 1000.0; };
  nlohmann::json j;
  j["ok"] = true;
  const guider::State state = s.have_vision ? s.vision.state : guider::State::kIdle;
  j["state"] = std::string(guider::to_string(state));
  const core::Measurement& m = s.vision.measurement;
  if (s.have_vision && m.state != core::TargetState::kNone) {
    j["box"] = box_json(m.box);
    j["confidence"] = m.peak;
    j["psr"] = m.psr;
  } else {
    j["box"] = nullptr;
    j["confidence"] = nullptr;
  }
  j["twist"] = {{"v_m_s", s.servo.twist.linear_m_s}, {"w_rad_s", s.servo.twist.angular_rad_s}};
  j["wheels"] = {{"left_rad_s", s.servo.wheels.left_rad_s}, {"right_rad_s", s.servo.wheels.right_rad_s}};
  j["estop_latched"] = s.servo.estop_latched;
  j["stop_reason"] = s.servo.stop_reason != nullptr ? nlohmann::json(s.servo.stop_reason) : nullptr;
  j["last_stop_reason"] = s.last_stop_reason != nullptr ? nlohmann::json(s.last_stop_reason) : nullptr;
  j["rates_hz"] = {{"frames", rates.frames_hz}, {"servo", rates.servo_hz}, {"range", rates.range_hz}};
  j["latency_ms"] = {{"capture_to_command_p50", ms(s.latency_p50_ms)},
                     {"capture_to_command_p99", ms(s.latency_p99_ms)},
                     {"capture_to_command_max", ms(s.latency_max_ms)},
                     {"capture_to_measurement_p50", ms(s.vision_p50_ms)},
                     {"capture_to_measurement_p99", ms(s.vision_p99_ms)}};
  j["servo_jitter_ms"] = {
      {"p50", ms(s.jitter_p50_ms)}, {"p99", ms(s.jitter_p99_ms)}, {"max", ms(s.jitter_max_ms)}};
  j["redetect_pass_ms"] = {{"passes", s.search_passes},
                           {"p50", ms(s.search_p50_ms)},
                           {"p99", ms(s.search_p99_ms)},
                           {"max", ms(s.search_max_ms)}};
  j["counters"] = {{"frames_captured", s.frames_captured}, {"frames_processed", s.frames_processed},
                   {"frames_dropped", s.frames_dropped},   {"capture_timeouts", s.capture_timeouts},
                   {"servo_cycles", s.servo_cycles},       {"servo_overruns", s.servo_overruns},
                   {"drive_errors", s.drive_errors},       {"range_readings", s.range_readings},
                   {"range_errors", s.range_errors},       {"transitions_dropped", s.transitions_dropped},
                   {"records_dropped", s.records_dropped}};
  return j;
}

ControlServer::ControlServer(std::string path) : path_(std::move(path)) {
  const sockaddr_un a = address(path_);
  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listen_fd_ < 0) throw std::runtime_error("control socket: socket(): " + errno_text());
  struct stat st {};
  if (::lstat(path_.c_str(), &st) == 0 && S_ISSOCK(st.st_mode)) ::unlink(path_.c_str());
  if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 ||
      ::listen(listen_fd_, 8) != 0) {
    const std::string why = errno_text();
    ::close(listen_fd_);
    listen_fd_ = -1;
    throw std::runtime_error(fmt::format("control socket {}: {}", path_, why));
  }
  ::chmod(path_.c_str(), 0660);  // owner and group (operators) may command
}

ControlServer::~ControlServer() {
  for (auto& c : clients_) ::close(c.fd);
  if (listen_fd_ >= 0) {
    ::close(listen_fd_);
    ::unlink(path_.c_str());
  }
}

bool ControlServer::poll_once(int timeout_ms, const RequestHandler& handle, int extra_fd) {
  std::vector<pollfd> fds;
  fds.push_back({listen_fd_, POLLIN, 0});
  if (extra_fd >= 0) fds.push_back({extra_fd, POLLIN, 0});
  const std::size_t first_client = fds.size();
  for (const auto& c : clients_) fds.push_back({c.fd, POLLIN, 0});
  if (::poll(fds.data(), fds.size(), timeout_ms) <= 0) return false;
  bool extra = extra_fd >= 0 && (fds[1].revents & POLLIN) != 0;
  for (std::size_t i = 0; i < clients_.size(); ++i)
    if (fds[first_client + i].revents != 0) serve(clients_[i], handle);
  std::erase_if(clients_, [](const Client& c) { return c.fd < 0; });
  if ((fds[0].revents & POLLIN) != 0) {
    for (;;) {
      const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
      if (fd < 0) break;
      if (clients_.size() >= kMaxClients) {
        write_all(fd, R"({"ok":false,"error":"too many clients"})"
                      "\n");
        ::close(fd);
        continue;
      }
      clients_.push_back({fd, {}});
    }
  }
  return extra;
}

void ControlServer::serve(Client& c, const RequestHandler& handle) {
  char buf[1024];
  for (;;) {
    const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
    if (n > 0) {
      c.in.append(buf, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    if (n < 0 && errno == EINTR) continue;
    ::close(c.fd);  // EOF or error
    c.fd = -1;
    return;
  }
  std::size_t nl;
  while ((nl = c.in.find('\n')) != std::string::npos) {
    const std::string line = c.in.substr(0, nl);
    c.in.erase(0, nl + 1);
    std::string error;
    nlohmann::json reply;
    if (auto req = parse_request(line, error)) {
      reply = handle(*req);
    } else {
      reply = {{"ok", false}, {"error", error}};
    }
    write_all(c.fd, reply.dump() + "\n");
  }
  if (c.in.size() > kMaxLine) {
    write_all(c.fd, R"({"ok":false,"error":"request line too long"})"
                    "\n");
    ::close(c.fd);
    c.fd = -1;
  }
}

std::string control_request(const std::string& socket_path, const std::string& line, int timeout_ms) {
  const sockaddr_un a = address(socket_path);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error("socket(): " + errno_text());
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const std::string why = errno_text();
    ::close(fd);
    throw std::runtime_error(fmt::format("cannot reach followd at {}: {}", socket_path, why));
  }
  write_all(fd, line + "\n");
  std::string reply;
  char buf[4096];
  pollfd p{fd, POLLIN, 0};
  while (reply.find('\n') == std::string::npos) {
    if (::poll(&p, 1, timeout_ms) <= 0) break;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    reply.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  if (const auto nl = reply.find('\n'); nl != std::string::npos) reply.resize(nl);
  if (reply.empty()) throw std::runtime_error(fmt::format("no reply from followd at {}", socket_path));
  return reply;
}

}  // namespace followd::app
