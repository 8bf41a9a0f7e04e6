// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "app/config.hpp"

using followd::app::Config;
using followd::app::ConfigError;
using followd::app::parse_config;
using followd::app::print_config;

namespace {

std::string problems_of(const std::string& text) {
  try {
    (void)parse_config(text, "test.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return {};
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(Config, empty_file_gives_defaults) {
  const Config c = parse_config("", "empty.toml");
  EXPECT_DOUBLE_EQ(c.servo.follow_distance_m, Config{}.servo.follow_distance_m);
}

TEST(Config, values_are_read) {
  const Config c = parse_config("[servo]\nfollow_distance_m = 3\n[camera]\nwidth_px = 800\n", "t.toml");
  EXPECT_DOUBLE_EQ(c.servo.follow_distance_m, 3.0);
  EXPECT_EQ(c.camera.width_px, 800);
}

TEST(Config, unknown_key_names_file_line_and_key) {
  const std::string p = problems_of("[servo]\nfollow_distance_m = 2.0\nfolow_band_m = 0.5\n");
  EXPECT_NE(p.find("test.toml:3:"), std::string::npos) << p;
  EXPECT_NE(p.find("servo.folow_band_m"), std::string::npos) << p;
  EXPECT_NE(p.find("unknown key"), std::string::npos) << p;
}

TEST(Config, unknown_section_is_an_error) {
  const std::string p = problems_of("[sevro]\nk1 = 1.0\n");
  EXPECT_NE(p.find("'sevro'"), std::string::npos) << p;
}

TEST(Config, wrong_type_names_the_key) {
  const std::string p = problems_of("[servo]\nfollow_distance_m = \"two\"\n");
  EXPECT_NE(p.find("test.toml:2:"), std::string::npos) << p;
  EXPECT_NE(p.find("servo.follow_distance_m"), std::string::npos) << p;
  EXPECT_NE(p.find("expected a number"), std::string::npos) << p;
}

TEST(Config, out_of_range_names_the_key_and_range) {
  const std::string p = problems_of("[camera]\nfx_px = -5.0\n");
  EXPECT_NE(p.find("camera.fx_px"), std::string::npos) << p;
  EXPECT_NE(p.find("out of range"), std::string::npos) << p;
}

TEST(Config, bad_choice_lists_the_choices) {
  const std::string p = problems_of("[drive]\nbackend = \"ethercat\"\n");
  EXPECT_NE(p.find("drive.backend"), std::string::npos) << p;
  EXPECT_NE(p.find("\"canopen\""), std::string::npos) << p;
}

TEST(Config, cross_field_check_reports) {
  const std::string p = problems_of("[camera.source]\nbackend = \"replay\"\n");
  EXPECT_NE(p.find("camera.source.replay_path"), std::string::npos) << p;
}

TEST(Config, syntax_error_names_the_line) {
  const std::string p = problems_of("[servo]\nfollow_distance_m = = 2\n");
  EXPECT_NE(p.find("test.toml:2:"), std::string::npos) << p;
}

TEST(Config, every_problem_is_reported_not_only_the_first) {
  const std::string p = problems_of("[servo]\nfollow_distance_m = -1.0\nbogus = 1\n");
  EXPECT_NE(p.find("follow_distance_m"), std::string::npos) << p;
  EXPECT_NE(p.find("bogus"), std::string::npos) << p;
}

TEST(Config, printed_config_parses_back_to_the_same_text) {
  Config c;
  c.servo.follow_distance_m = 2.75;
  c.camera.width_px = 1280;
  const std::string text = print_config(c);
  const Config back = parse_config(text, "printed.toml");
  EXPECT_DOUBLE_EQ(back.servo.follow_distance_m, 2.75);
  EXPECT_EQ(back.camera.width_px, 1280);
  EXPECT_EQ(print_config(back), text);
}

TEST(Config, printed_keys_carry_unit_and_default) {
  const std::string text = print_config(Config{});
  EXPECT_NE(text.find("# desired distance to the person [m, range [0.5, 10.0]] (default 2.0)\n"
                      "follow_distance_m = 2.0"),
            std::string::npos)
      << text;
}

// The shipped file is the printed defaults: it documents every key, and a
// change of a default or a new key without regenerating it fails here.
// Regenerate with: build/bin/followd --print-config > config/followd.toml
TEST(Config, shipped_config_is_complete_and_current) {
  const std::string path = std::string(FOLLOWD_SOURCE_DIR) + "/config/followd.toml";
  const std::string shipped = read_file(path);
  ASSERT_FALSE(shipped.empty()) << path;
  EXPECT_NO_THROW((void)parse_config(shipped, path));
  EXPECT_EQ(shipped, print_config(Config{}))
      << "config/followd.toml is out of date: regenerate it with followd --print-config";
}

TEST(Config, range_layout_that_cannot_meet_range_fresh_s_is_an_error_naming_the_key) {
  // The default three sensors: 3 x 50 ms + 39 ms = 189 ms <= 0.2 s.
  EXPECT_EQ(problems_of(""), "");
  // A fourth sensor: 4 x 50 ms + 39 ms = 239 ms.
  std::string four;
  for (int i = 0; i < 4; ++i)
    four += "[[range.sensors]]\nname = \"s" + std::to_string(i) +
            "\"\nchip = \"gpiochip0\"\ntrigger_line = " + std::to_string(2 * i) +
            "\necho_line = " + std::to_string(2 * i + 1) + "\n";
  const std::string p = problems_of(four);
  EXPECT_NE(p.find("servo.range_fresh_s"), std::string::npos) << p;
  EXPECT_NE(p.find("239.0 ms old"), std::string::npos) << p;
  // ... unless the servo accepts older readings, or nothing is fired.
  EXPECT_EQ(problems_of(four + "[servo]\nrange_fresh_s = 0.25\n"), "");
  EXPECT_EQ(problems_of(four + "[range]\nbackend = \"none\"\n"), "");
}
