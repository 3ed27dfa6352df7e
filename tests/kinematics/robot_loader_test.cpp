// The robot model loader: errors name file, line and key.

#include "daemon/config/robot_loader.hpp"

#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "daemon/config/config_error.hpp"

namespace {

std::string read_model() {
  std::ifstream in(VALVED_SOURCE_DIR "/etc/robot/baxter.yaml");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string write_temp(const std::string& text, const char* name) {
  const std::string path = std::string(VALVED_BINARY_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(RobotLoader, LoadsTheProjectModel) {
  const auto d = valved::load_robot_description(VALVED_SOURCE_DIR "/etc/robot/baxter.yaml");
  EXPECT_EQ(d.arm(kinematics::Side::kRight).joints[3].name, "right_e1");
  EXPECT_DOUBLE_EQ(d.arm(kinematics::Side::kLeft).joints[1].lower, -2.147);
}

TEST(RobotLoader, InvertedLimitNamesFileLineAndKey) {
  std::string text = read_model();
  const std::string good = "lower: -0.05, upper: 2.618";
  const auto at = text.find(good);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, good.size(), "lower: 2.7, upper: 2.618");
  const std::size_t line = std::count(text.begin(), text.begin() + static_cast<long>(at), '\n') + 1;
  const std::string path = write_temp(text, "bad_limit_baxter.yaml");
  try {
    (void)valved::load_robot_description(path);
    FAIL() << "no error";
  } catch (const valved::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path + ":" + std::to_string(line) + ":"), std::string::npos) << what;
    EXPECT_NE(what.find("lower"), std::string::npos) << what;
    EXPECT_NE(what.find("arms.left.joints"), std::string::npos) << what;
    EXPECT_EQ(e.line(), static_cast<int>(line));
  }
  std::remove(path.c_str());
}

TEST(RobotLoader, MissingVelocityLimitIsNamed) {
  std::string text = read_model();
  const std::string good = "velocity: 4.0, effort: 15.0}";
  const auto at = text.find(good);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, good.size(), "velocity: -1.0, effort: 15.0}");
  const std::string path = write_temp(text, "bad_velocity_baxter.yaml");
  try {
    (void)valved::load_robot_description(path);
    FAIL() << "no error";
  } catch (const valved::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("velocity"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path + ":"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

}  // namespace
