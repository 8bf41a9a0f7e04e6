// SPDX-License-Identifier: Apache-2.0
// The service end to end: `followd run --config config/followd-sim.toml`
// under a fake service manager (our own NOTIFY_SOCKET), then start, status,
// a bad request, SIGTERM, exit 0, the zero command and the log.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/control.hpp"

namespace fs = std::filesystem;

namespace {

const char* kFollowd = FOLLOWD_BINARY;
const char* kVideo = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";

/// A datagram socket standing in for systemd's notification socket.
class NotifySocket {
 public:
  explicit NotifySocket(const fs::path& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path_.c_str(), sizeof a.sun_path - 1);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) ADD_FAILURE() << "bind notify socket";
  }
  ~NotifySocket() {
    ::close(fd_);
    fs::remove(path_);
  }
  /// Collects messages until one contains `what` or the time-out passes.
  bool wait_for(const std::string& what, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (received_.find(what) != std::string::npos) return true;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 100) > 0) {
        char buf[4096];
        const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
        if (n > 0) received_.append(buf, static_cast<std::size_t>(n)).append("\n");
      }
    }
    return received_.find(what) != std::string::npos;
  }
  [[nodiscard]] const std::string& received() const { return received_; }

 private:
  fs::path path_;
  int fd_ = -1;
  std::string received_;
};

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(FollowdRun, sim_service_starts_follows_reports_and_stops_cleanly_on_sigterm) {
  if (!fs::exists(kVideo)) GTEST_SKIP() << kVideo << " absent (opencv-doc not installed)";
  const fs::path dir = fs::temp_directory_path() / ("followd-run-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  NotifySocket notify(dir / "notify.sock");
  const fs::path log = dir / "followd.log";
  const std::string config = std::string(FOLLOWD_SOURCE_DIR) + "/config/followd-sim.toml";

  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // Child: the daemon, in the scratch dir (its control socket is relative).
    if (::chdir(dir.c_str()) != 0) _exit(120);
    ::setenv("NOTIFY_SOCKET", (dir / "notify.sock").c_str(), 1);
    ::setenv("WATCHDOG_USEC", "1000000", 1);
    const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, 1);
    ::dup2(out, 2);
    ::execl(kFollowd, kFollowd, "run", "--config", config.c_str(), static_cast<char*>(nullptr));
    _exit(121);
  }
  const auto kill_child = [&] {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
  };

  if (!notify.wait_for("READY=1", std::chrono::seconds(20))) {
    kill_child();
    FAIL() << "no READY=1; log:\n" << read_file(log);
  }
  const std::string sock = (dir / "followd-sim.sock").string();

  // A bad request is refused and changes nothing.
  auto reply = nlohmann::json::parse(followd::app::control_request(sock, R"({"cmd":"strat"})"));
  EXPECT_FALSE(reply["ok"].get<bool>());
  reply = nlohmann::json::parse(followd::app::control_request(sock, R"({"cmd":"status"})"));
  EXPECT_EQ(reply["state"], "IDLE");

  // vtest.avi frame 0: a pedestrian around (350, 180) -- any valid box will
  // do, the state machine only needs the tracker to accept it.
  reply =
      nlohmann::json::parse(followd::app::control_request(sock, R"({"cmd":"start","box":[350,180,40,110]})"));
  EXPECT_TRUE(reply["ok"].get<bool>()) << reply.dump();

  // Wait until the worker has acted on it (next frame: at 10 FPS within ~0.1 s).
  nlohmann::json status;
  for (int i = 0; i < 50; ++i) {
    status = nlohmann::json::parse(followd::app::control_request(sock, R"({"cmd":"status"})"));
    if (status["state"] != "IDLE") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(status["ok"].get<bool>());
  EXPECT_NE(status["state"], "IDLE") << status.dump();
  EXPECT_GT(status["counters"]["servo_cycles"].get<std::uint64_t>(), 0u);
  EXPECT_GT(status["counters"]["frames_processed"].get<std::uint64_t>(), 0u);
  ASSERT_TRUE(status.contains("latency_ms"));
  ASSERT_TRUE(status.contains("rates_hz"));
  // WATCHDOG_USEC = 1 s: pings every 0.5 s while all four threads beat.
  EXPECT_TRUE(notify.wait_for("WATCHDOG=1", std::chrono::seconds(3))) << notify.received();

  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  int wstatus = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  pid_t done = 0;
  while ((done = ::waitpid(pid, &wstatus, WNOHANG)) == 0 && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (done == 0) {
    kill_child();
    FAIL() << "followd did not exit within 10 s of SIGTERM; log:\n" << read_file(log);
  }
  const std::string text = read_file(log);
  ASSERT_TRUE(WIFEXITED(wstatus)) << text;
  EXPECT_EQ(WEXITSTATUS(wstatus), 0) << text;
  EXPECT_TRUE(notify.wait_for("STOPPING=1", std::chrono::seconds(1))) << notify.received();
  EXPECT_NE(text.find("control: start box [350, 180, 40, 110] accepted"), std::string::npos) << text;
  EXPECT_NE(text.find("state IDLE -> FOLLOW"), std::string::npos) << text;
  EXPECT_NE(text.find("SIGTERM received"), std::string::npos) << text;
  EXPECT_NE(text.find("zero commanded, drives at rest"), std::string::npos) << text;
  EXPECT_NE(text.find("devices deactivated"), std::string::npos) << text;
  fs::remove_all(dir);
}

TEST(FollowdRun, unknown_backend_fails_at_start_up_naming_the_key) {
  const fs::path dir = fs::temp_directory_path() / ("followd-bad-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path cfg = dir / "bad.toml";
  std::ofstream(cfg) << "[camera.source]\nbackend = \"sim\"\n[drive]\nbackend = \"sim\"\n"
                        "[range]\nbackend = \"none\"\n[daemon]\ncontrol_socket = \""
                     << (dir / "c.sock").string() << "\"\nlock_memory = false\n";
  const std::string cmd =
      std::string(kFollowd) + " run --config " + cfg.string() + " > " + (dir / "out.log").string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  const std::string text = read_file(dir / "out.log");
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 1) << text;
  EXPECT_NE(text.find("camera.source.backend"), std::string::npos) << text;
  fs::remove_all(dir);
}

}  // namespace
