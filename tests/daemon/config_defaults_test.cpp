// One set of defaults: the initialisers of the config's structs (the modules' parameter structs
// where a section configures a module). An empty config file runs with exactly those, and
// etc/valved.yaml sets only what differs from them, or says why it restates a default.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "daemon/config/config.hpp"
#include "daemon/config/config_error.hpp"
#include "daemon/config/core_params.hpp"
#include "daemon/config/yaml_node.hpp"
#include "scratch_etc.hpp"

namespace fs = std::filesystem;

namespace {

/// A scratch copy of etc/ (so the default relative paths resolve) with an empty config beside
/// the shipped one.
class ConfigDefaults : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = daemon_test::scratch_etc("valved-config-defaults");
    std::ofstream(dir_ / "empty.yaml") << "{}\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string empty() const { return (dir_ / "empty.yaml").string(); }
  std::string shipped() const { return (dir_ / "valved.yaml").string(); }

  fs::path dir_;
};

using Values = std::map<std::string, std::string>;

Values values(const valved::Config& c) {
  Values v;
  for (const auto& [key, value] : valved::config_values(c)) v[key] = value;
  return v;
}

/// Every leaf key of a YAML mapping ("control.kp", "procedure.park_left_rad", ...) with its line.
void leaves(const valved::YamlNode& n, const std::string& prefix,
            std::vector<std::pair<std::string, int>>& out) {
  for (const auto& [k, v] : n.map) {
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    if (v.kind == valved::YamlNode::Kind::kMapping) {
      leaves(v, key, out);
    } else {
      out.emplace_back(key, v.key_line);
    }
  }
}

std::vector<std::string> lines_of(const std::string& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

bool has_comment(const std::string& line) {
  return line.find('#') != std::string::npos;
}
bool is_comment(const std::string& line) {
  const auto first = line.find_first_not_of(' ');
  return first != std::string::npos && line[first] == '#';
}

}  // namespace

TEST_F(ConfigDefaults, AnEmptyConfigRunsWithTheStructsInitialisers) {
  const valved::Config loaded = valved::load_config(empty());

  valved::Config defaults;  // the documented defaults: the structs' own initialisers
  defaults.file = empty();
  for (std::string* p : {&defaults.robot.model, &defaults.backend.scene, &defaults.dds.config}) {
    *p = (dir_ / *p).lexically_normal().string();  // relative to the file, as the reader resolves them
  }
  const Values want = values(defaults);
  const Values got = values(loaded);
  EXPECT_EQ(got.size(), want.size());
  for (const auto& [key, value] : want) {
    ASSERT_TRUE(got.count(key)) << key;
    EXPECT_EQ(got.at(key), value) << key;
  }
  EXPECT_EQ(valved::to_yaml(loaded), valved::to_yaml(defaults));

  // And the control core is built from those: its parameters are the fsm's and kinematics'
  // initialisers but for what the daemon's own keys set (head intrinsics, the largest turn).
  const fsm::CoreParams core = valved::to_core_params(loaded);
  const fsm::CoreParams plain;
  EXPECT_EQ(core.control.kp, plain.control.kp);
  EXPECT_EQ(core.plan_joint_speed, plain.plan_joint_speed);
  EXPECT_EQ(core.machine.looking_radius_m, plain.machine.looking_radius_m);
  EXPECT_EQ(core.machine.turn_play_rad, plain.machine.turn_play_rad);
  EXPECT_EQ(core.machine.park_q[1], plain.machine.park_q[1]);
  EXPECT_EQ(core.head_camera, static_cast<const vision::CameraModel&>(loaded.cameras.head));
  EXPECT_EQ(core.head_camera, plain.head_camera);  // one camera model, one set of defaults
}

TEST_F(ConfigDefaults, EveryKeyTheShippedFileSetsDiffersFromItsDefaultOrSaysWhy) {
  const valved::Config shipped_config = valved::load_config(shipped());
  const Values is = values(shipped_config);
  const Values by_default = values(valved::load_config(empty()));
  std::vector<std::pair<std::string, int>> keys;
  leaves(valved::parse_yaml_file(shipped()), "", keys);
  ASSERT_FALSE(keys.empty());
  const std::vector<std::string> text = lines_of(shipped());
  int restated = 0;
  for (const auto& [key, line] : keys) {
    ASSERT_TRUE(is.count(key)) << key << " is not a key of the table";
    if (is.at(key) != by_default.at(key)) continue;
    ++restated;
    const std::size_t i = static_cast<std::size_t>(line - 1);
    const bool says_why = has_comment(text.at(i)) || (i > 0 && is_comment(text.at(i - 1)));
    EXPECT_TRUE(says_why) << "etc/valved.yaml:" << line << ": " << key << " restates its default ("
                          << is.at(key) << ") without a comment saying why";
  }
  EXPECT_LT(restated, static_cast<int>(keys.size()));  // the file does set things
}

TEST_F(ConfigDefaults, TheHandCamerasSquareToleranceIsOneDefault) {
  // Once 0.25 in the code and 0.4 in etc/valved.yaml: the value in effect is the default now,
  // and the shipped file does not set it.
  EXPECT_EQ(valved::load_config(shipped()).vision.square_tolerance, valved::VisionConfig{}.square_tolerance);
  std::vector<std::pair<std::string, int>> keys;
  leaves(valved::parse_yaml_file(shipped()), "", keys);
  EXPECT_TRUE(std::none_of(keys.begin(), keys.end(),
                           [](const auto& k) { return k.first == "vision.square_tolerance"; }));
}
