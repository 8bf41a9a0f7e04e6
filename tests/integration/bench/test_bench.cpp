// SPDX-License-Identifier: Apache-2.0
// GCC 12 at -O3 reports a false "potential null pointer dereference" inside
// nlohmann/json.hpp and <streambuf> when this file parses the report.
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

namespace {

nlohmann::json run_bench(const std::string& drive, const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() / ("followd_bench_" + name + ".json");
  std::filesystem::remove(path);
  const std::string cmd = std::string(FOLLOWD_BIN) +
                          " --log-level warn -c " FOLLOWD_SOURCE_DIR
                          "/tests/integration/bench/bench_ci.toml bench --drive " +
                          drive + " --simulate --json " + path.string();
  const int rc = std::system(cmd.c_str());
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "no report from: " << cmd;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  EXPECT_FALSE(j.is_discarded());
  EXPECT_EQ(rc, j.value("pass", false) ? 0 : 256) << "exit status must follow the report";
  return j;
}

void check_report(const nlohmann::json& r) {
  ASSERT_TRUE(r.contains("scenarios"));
  std::set<std::string> names;
  for (const auto& s : r["scenarios"]) {
    names.insert(s["name"].get<std::string>());
    EXPECT_TRUE(s["pass"].get<bool>()) << s.dump();
    EXPECT_FALSE(s.value("skipped", false)) << "simulated drives support every fault: " << s.dump();
  }
  const std::set<std::string> expected = {"bring_up",    "motion_profile", "drive_fault",
                                          "bus_silence", "master_stopped", "final_stop"};
  EXPECT_EQ(names, expected);
  EXPECT_TRUE(r["pass"].get<bool>());
  // Commands at the servo loop's rate: rate_hz = 100 of the default fl-servo
  // row (bench_ci.toml keeps the thread table), so every 1000 / 100 = 10 ms.
  EXPECT_DOUBLE_EQ(r.value("command_period_ms", 0.0), 10.0);
  // The profile has five segments; four are steps with a measured latency.
  ASSERT_EQ(r["profile"]["segments"].size(), 5U);
  EXPECT_EQ(r["profile"]["latency_ms"]["count"].get<int>(), 4);
  EXPECT_GT(r["profile"]["tracking_rms_rad_s"].get<double>(), 0.0);
  for (const auto& s : r["scenarios"]) {
    if (s["name"] == "master_stopped") {
      // Stopped by the drives themselves, within their loss time-out + ramp.
      EXPECT_LE(s["stopped_ms"].get<double>(), s["bound_ms"].get<double>());
    }
  }
}

}  // namespace

TEST(Bench, canopen_against_cia402_simulator_passes_every_scenario) {
  const auto r = run_bench("canopen", "canopen");
  EXPECT_NE(r.value("backend", std::string{}).find("in-memory bus"), std::string::npos);
  check_report(r);
}

TEST(Bench, modbus_against_slave_simulator_on_a_pty_passes_every_scenario) {
  const auto r = run_bench("modbus", "modbus");
  EXPECT_NE(r.value("backend", std::string{}).find("pty"), std::string::npos);
  check_report(r);
}
