// SPDX-License-Identifier: Apache-2.0
// followctl: talk to a running followd over its control socket.
//   followctl status | start [x,y,w,h] | stop | clear-estop   [--socket PATH]
// Exit status: 0 accepted, 1 refused by the daemon, 2 daemon unreachable / usage.
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/control.hpp"

int main(int argc, char** argv) {
  CLI::App app{"followctl: control a running followd (JSON lines over its Unix socket)"};
  std::string socket = "/run/followd/control.sock";
  std::string box;
  bool raw = false;
  app.add_option("-s,--socket", socket, "control socket of the daemon (daemon.control_socket)");
  app.add_flag("--raw", raw, "print the reply line as received (default: indented)");
  app.require_subcommand(1);
  app.add_subcommand("status", "state, box, confidence, rates, latencies, counters");
  CLI::App* start = app.add_subcommand("start", "follow BOX, or acquire the person nearest the centre");
  start->add_option("box", box, "x,y,w,h in image pixels (0-based)");
  app.add_subcommand("stop", "stop following (robot comes to rest)");
  app.add_subcommand("clear-estop", "clear a latched E-STOP");
  CLI11_PARSE(app, argc, argv);

  const std::string cmd = app.get_subcommands().front()->get_name();
  nlohmann::json req = {{"cmd", cmd}};
  if (cmd == "start" && !box.empty()) {
    std::stringstream ss(box);
    nlohmann::json values = nlohmann::json::array();
    std::string part;
    while (std::getline(ss, part, ',')) {
      try {
        values.push_back(std::stod(part));
      } catch (const std::exception&) {
        std::cerr << "followctl: box must be x,y,w,h numbers: " << box << '\n';
        return 2;
      }
    }
    req["box"] = values;  // the daemon checks count and values
  }
  try {
    const std::string reply = followd::app::control_request(socket, req.dump());
    const nlohmann::json j = nlohmann::json::parse(reply, nullptr, false);
    std::cout << (raw || j.is_discarded() ? reply : j.dump(2)) << '\n';
    return !j.is_discarded() && j.value("ok", false) ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "followctl: " << e.what() << '\n';
    return 2;
  }
}
