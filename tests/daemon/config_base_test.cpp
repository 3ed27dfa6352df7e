// `base: FILE`: a config file starts from another's values and names only what differs. The
// shipped deployment files (the DDS demo, the real Baxter) are etc/valved.yaml with their own keys.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "daemon/config/config.hpp"
#include "daemon/config/config_error.hpp"
#include "daemon/config/yaml_node.hpp"
#include "scratch_etc.hpp"

namespace fs = std::filesystem;

namespace {

using Values = std::map<std::string, std::string>;

Values values(const valved::Config& c) {
  Values v;
  for (const auto& [key, value] : valved::config_values(c)) v[key] = value;
  return v;
}

/// Every leaf key a YAML mapping sets ("control.kp", "cameras.head.device", ...).
void leaves(const valved::YamlNode& n, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& [k, v] : n.map) {
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    if (v.kind == valved::YamlNode::Kind::kMapping) {
      leaves(v, key, out);
    } else {
      out.push_back(key);
    }
  }
}

class ConfigBase : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = daemon_test::scratch_etc("valved-config-base"); }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }

  fs::path dir_;
};

}  // namespace

// make demo-dds once ran the built-in defaults, not etc/valved.yaml's tuning (line_kp 0.8 for
// 3, no speed floor, other looking and park poses), while its file said it differed only in its
// own keys: each deployment file must equal etc/valved.yaml everywhere it does not speak.
TEST_F(ConfigBase, ShippedDeploymentFilesAreValvedYamlExceptTheirOwnKeys) {
  const Values shipped = values(valved::load_config((dir_ / "valved.yaml").string()));
  for (const char* name : {"valved-dds-demo.yaml", "valved-baxter.yaml"}) {
    const std::string path = (dir_ / name).string();
    const Values deployed = values(valved::load_config(path));
    std::vector<std::string> own;
    leaves(valved::parse_yaml_file(path), "", own);
    ASSERT_EQ(deployed.size(), shipped.size()) << name;
    int differing = 0;
    for (const auto& [key, value] : shipped) {
      const bool is_own = std::find(own.begin(), own.end(), key) != own.end();
      const auto it = deployed.find(key);
      ASSERT_NE(it, deployed.end()) << name << ": " << key;
      if (!is_own) {
        EXPECT_EQ(it->second, value) << name << ": " << key << " is not etc/valved.yaml's";
      } else if (it->second != value) {
        ++differing;
      }
    }
    EXPECT_GT(differing, 0) << name << " changes nothing";
  }
}

TEST_F(ConfigBase, ThisFilesKeysOverTheBasesAndTheRestKept) {
  const std::string p = write("site.yaml", "base: valved.yaml\ncontrol:\n  kp: 0.5\n");
  const valved::Config base = valved::load_config((dir_ / "valved.yaml").string());
  const valved::Config c = valved::load_config(p);
  EXPECT_DOUBLE_EQ(c.control.kp, 0.5);
  EXPECT_DOUBLE_EQ(c.control.ko, base.control.ko);
  EXPECT_DOUBLE_EQ(c.core.line_kp, base.core.line_kp);
  EXPECT_DOUBLE_EQ(c.procedure.zoom_distance_m, base.procedure.zoom_distance_m);
  EXPECT_EQ(c.file, p);
}

TEST_F(ConfigBase, PathsResolveAgainstTheFileThatNamesThem) {
  // The base's robot model is the base's (etc/robot/...); the scene this file names is beside it.
  fs::create_directories(dir_ / "site");
  fs::copy_file(dir_ / "scenes" / "paper.yaml", dir_ / "site" / "mine.yaml");
  const std::string p = write("site/site.yaml", "base: ../valved.yaml\nbackend:\n  scene: mine.yaml\n");
  const valved::Config c = valved::load_config(p);
  EXPECT_EQ(fs::weakly_canonical(c.robot.model), fs::weakly_canonical(dir_ / "robot" / "baxter.yaml"));
  EXPECT_EQ(fs::weakly_canonical(c.backend.scene), fs::weakly_canonical(dir_ / "site" / "mine.yaml"));
  EXPECT_EQ(fs::weakly_canonical(c.dds.config), fs::weakly_canonical(dir_ / "cyclonedds-loopback.xml"));
}

TEST_F(ConfigBase, ABaseThatLeadsBackIsAnError) {
  const std::string a = write("a.yaml", "base: b.yaml\n");
  write("b.yaml", "base: a.yaml\n");
  try {
    (void)valved::load_config(a);
    FAIL() << "expected a ConfigError";
  } catch (const valved::ConfigError& e) {
    EXPECT_EQ(e.key(), "base") << e.what();
    EXPECT_NE(std::string(e.what()).find("includes itself"), std::string::npos) << e.what();
  }
}

TEST_F(ConfigBase, AMissingBaseIsNamed) {
  const std::string p = write("site.yaml", "control:\n  kp: 0.5\nbase: nowhere.yaml\n");
  try {
    (void)valved::load_config(p);
    FAIL() << "expected a ConfigError";
  } catch (const valved::ConfigError& e) {
    EXPECT_EQ(e.key(), "base") << e.what();
    EXPECT_EQ(e.line(), 3) << e.what();
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos) << e.what();
  }
}
