// SPDX-License-Identifier: Apache-2.0
// One key per setting: the search time-out belongs to the guider's state
// machine, the servo loop rate to the fl-servo thread row. The keys that used
// to duplicate them are refused with a message naming the owner.
#include <gtest/gtest.h>

#include <string>

#include "app/config.hpp"

namespace followd::app {
namespace {

std::string error_of(const std::string& text) {
  try {
    (void)parse_config(text, "old.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigKeys, old_servo_search_timeout_is_refused_naming_the_guider_key) {
  const std::string e = error_of("[servo]\nsearch_timeout_s = 5.0\n");
  EXPECT_NE(e.find("old.toml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("'servo.search_timeout_s'"), std::string::npos) << e;
  EXPECT_NE(e.find("guider.search_timeout_s"), std::string::npos) << e;
}

TEST(ConfigKeys, old_redetect_search_timeout_is_refused_naming_the_guider_key) {
  const std::string e = error_of("[redetect.rules]\nsearch_timeout_s = 30.0\n");
  EXPECT_NE(e.find("'redetect.rules.search_timeout_s'"), std::string::npos) << e;
  EXPECT_NE(e.find("guider.search_timeout_s"), std::string::npos) << e;
}

TEST(ConfigKeys, old_servo_rate_is_refused_naming_the_thread_row) {
  const std::string e = error_of("[servo]\nrate_hz = 50.0\n");
  EXPECT_NE(e.find("'servo.rate_hz'"), std::string::npos) << e;
  EXPECT_NE(e.find("fl-servo"), std::string::npos) << e;
}

TEST(ConfigKeys, servo_law_takes_the_time_out_from_the_guider_and_the_rate_from_the_thread_row) {
  const Config c = parse_config(
      "[guider]\nsearch_timeout_s = 5.0\n"
      "[[daemon.threads]]\nname = \"fl-capture\"\n"
      "[[daemon.threads]]\nname = \"fl-vision\"\n"
      "[[daemon.threads]]\nname = \"fl-servo\"\nrate_hz = 50.0\n"
      "[[daemon.threads]]\nname = \"fl-range\"\nrate_hz = 20.0\n",
      "t.toml");
  const servo::ServoParams s = servo_params(c);
  EXPECT_DOUBLE_EQ(s.search_timeout_s, 5.0);
  EXPECT_DOUBLE_EQ(s.rate_hz, 50.0);
  // The printed configuration has each of them once.
  const std::string printed = print_config(c);
  std::size_t timeouts = 0;
  for (std::size_t at = printed.find("\nsearch_timeout_s ="); at != std::string::npos;
       at = printed.find("\nsearch_timeout_s =", at + 1))
    ++timeouts;
  EXPECT_EQ(timeouts, 1u) << "search_timeout_s must be a key of [guider] only";
}

}  // namespace
}  // namespace followd::app
