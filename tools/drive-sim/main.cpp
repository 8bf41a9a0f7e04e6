// SPDX-License-Identifier: Apache-2.0
// followd-drive-sim --can vcan0 [--node 1 --node 2] [--duration-s S]
// Runs one simulated CiA 402 drive per node id, each on its own raw CAN
// socket, until SIGINT/SIGTERM (or the duration). SIGUSR1 injects an
// over-current fault (EMCY 0x2310) into the first node, so a bench on
// another process can test the drive-fault path. Prints one status line per
// node every --status-period-s.
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "hal/linux/can_socket.hpp"
#include "hal/sim/cia402_drive_sim.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_fault = 0;
void on_stop(int) { g_stop = 1; }
void on_fault(int) { g_fault = 1; }
}  // namespace

int main(int argc, char** argv) {
  using namespace followd;
  CLI::App app{"followd-drive-sim: simulated CiA 402 drives on a SocketCAN interface"};
  std::string iface;
  std::vector<int> nodes;
  double duration_s = 0.0;
  double status_period_s = 1.0;
  app.add_option("--can", iface, "SocketCAN interface (e.g. vcan0)")->required();
  app.add_option("--node,--nodes", nodes, "node ids of the simulated drives (repeat or 1,2; default 1 and 2)")
      ->delimiter(',')
      ->check(CLI::Range(1, 127));
  app.add_option("--duration-s", duration_s, "exit after this long (0: until SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--status-period-s", status_period_s, "status line period (0: none)")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  if (nodes.empty()) nodes = {1, 2};

  std::vector<std::unique_ptr<hal::can::SocketCan>> sockets;
  std::vector<std::unique_ptr<hal::sim::Cia402DriveSim>> sims;
  std::vector<hal::sim::Cia402DriveSim*> raw;
  for (int id : nodes) {
    auto s = std::make_unique<hal::can::SocketCan>();
    std::string error;
    if (s->open(iface, error) != hal::Status::kOk) {
      std::cerr << "followd-drive-sim: " << error << '\n';
      return 1;
    }
    sims.push_back(std::make_unique<hal::sim::Cia402DriveSim>(*s, static_cast<std::uint8_t>(id)));
    raw.push_back(sims.back().get());
    sockets.push_back(std::move(s));
  }
  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);
  std::signal(SIGUSR1, on_fault);
  std::printf("followd-drive-sim: %zu drive(s) on %s\n", sims.size(), iface.c_str());
  std::fflush(stdout);

  const auto start = core::MonotonicClock::now();
  auto next_status = start;
  {
    hal::sim::Cia402SimThread thread(raw, std::chrono::milliseconds(1));
    while (g_stop == 0) {
      const auto now = core::MonotonicClock::now();
      if (duration_s > 0.0 && now - start > core::from_seconds(duration_s)) break;
      if (g_fault != 0) {
        g_fault = 0;
        sims.front()->inject_fault(hal::canopen::kEmcyOverCurrent);
      }
      if (status_period_s > 0.0 && now >= next_status) {
        for (const auto& s : sims) {
          const auto snap = s->snapshot();
          std::printf("node %u: nmt %s, %s, velocity %.0f counts/s, error 0x%04X, heartbeat losses %u\n",
                      unsigned{s->node_id()}, std::string(hal::canopen::to_string(snap.nmt)).c_str(),
                      std::string(hal::canopen::to_string(snap.state)).c_str(), snap.velocity_counts_s,
                      unsigned{snap.error_code}, snap.heartbeat_losses);
        }
        std::fflush(stdout);
        next_status = now + core::from_seconds(status_period_s);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  return 0;
}
