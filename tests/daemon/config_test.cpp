// Every class of bad configuration input gives a ConfigError naming file, line and key.
#include "daemon/config/config.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "daemon/config/config_error.hpp"
#include "daemon/config/core_params.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "kinematics/arm.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "scratch_etc.hpp"
#include "sim/world.hpp"

namespace fs = std::filesystem;

namespace {

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A scratch copy of etc/ in which valved.yaml can be edited, so relative paths still resolve.
class ConfigFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = daemon_test::scratch_etc("valved-config-test");
    original_ = read_file(dir_ / "valved.yaml");
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Writes valved.yaml with `from` replaced by `to` (which must occur), returns its path and the
  /// 1-based line where the replacement starts.
  std::pair<std::string, int> write_with(const std::string& from, const std::string& to) {
    const auto pos = original_.find(from);
    EXPECT_NE(pos, std::string::npos) << "fixture text not found: " << from;
    std::string text = original_;
    text.replace(pos, from.size(), to);
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
    const fs::path p = dir_ / "valved.yaml";
    std::ofstream(p) << text;
    return {p.string(), line};
  }

  std::string write_text(const std::string& text) {
    const fs::path p = dir_ / "valved.yaml";
    std::ofstream(p) << text;
    return p.string();
  }

  /// Loads and expects a ConfigError at `line` whose message names `key` and contains `what`.
  void expect_error(const std::string& path, int line, const std::string& key, const std::string& what) {
    try {
      (void)valved::load_config(path);
      FAIL() << "expected a ConfigError for " << key;
    } catch (const valved::ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(e.line(), line) << msg;
      EXPECT_EQ(e.key(), key) << msg;
      EXPECT_NE(msg.find(path + ":" + std::to_string(line) + ": " + key), std::string::npos) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
    }
  }

  fs::path dir_;
  std::string original_;
};

int run(const std::string& cmd, std::string* output) {
  std::FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  std::string out;
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int status = ::pclose(p);
  if (output != nullptr) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST(Config, ShippedFileLoadsWithThePapersValues) {
  const auto c = valved::load_config(std::string(VALVED_SOURCE_DIR) + "/etc/valved.yaml");
  EXPECT_DOUBLE_EQ(c.control.period_s, 0.02);
  EXPECT_DOUBLE_EQ(c.control.kp, 0.8);
  EXPECT_DOUBLE_EQ(c.control.ko, 0.7);
  EXPECT_DOUBLE_EQ(c.control.kj, 20.0);
  EXPECT_DOUBLE_EQ(c.cameras.left_hand.fx, 402.3);
  EXPECT_DOUBLE_EQ(c.cameras.left_hand.cx, 669.6);
  EXPECT_DOUBLE_EQ(c.cameras.left_hand.cy, 404.3);
  EXPECT_EQ(c.cameras.head.width, 1280);
  EXPECT_EQ(c.cameras.head.height, 800);
  EXPECT_FALSE(c.hand_camera.left.set);  // the robot model's mount stands
  EXPECT_FALSE(c.hand_camera.right.set);
  EXPECT_DOUBLE_EQ(c.vision.canny_low, 100.0);
  EXPECT_DOUBLE_EQ(c.vision.canny_high, 200.0);
  EXPECT_DOUBLE_EQ(c.procedure.filter_gate_rad, 1.3);
  EXPECT_DOUBLE_EQ(c.procedure.filter_sigmas, 2.0);
  EXPECT_TRUE(fs::path(c.robot.model).is_absolute() || fs::exists(c.robot.model));
  EXPECT_TRUE(fs::exists(c.robot.model));
  EXPECT_TRUE(fs::exists(c.dds.config));
}

TEST(Config, ShippedRobotModelLoads) {
  const auto d = valved::load_robot_description(std::string(VALVED_SOURCE_DIR) + "/etc/robot/baxter.yaml");
  EXPECT_EQ(d.arms[0].joints[0].name, "left_s0");
  EXPECT_EQ(d.arms[1].joints[6].name, "right_w2");
  EXPECT_DOUBLE_EQ(d.arms[0].joints[1].lower, -2.147);
  EXPECT_DOUBLE_EQ(d.arms[1].mount.xyz.y(), -0.219645);
  EXPECT_DOUBLE_EQ(d.finger_thickness, 0.012);
}

TEST_F(ConfigFixture, MissingFileNamesIt) {
  const std::string p = (dir_ / "nope.yaml").string();
  try {
    (void)valved::load_config(p);
    FAIL();
  } catch (const valved::ConfigError& e) {
    EXPECT_EQ(e.file(), p);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
}

TEST_F(ConfigFixture, UnreadableFileIsAnError) {
  const std::string p = (dir_ / "robot").string();  // a directory
  try {
    (void)valved::load_config(p);
    FAIL();
  } catch (const valved::ConfigError& e) {
    EXPECT_EQ(e.file(), p);
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
}

TEST_F(ConfigFixture, YamlSyntaxErrorNamesTheLine) {
  const auto [p, line] = write_with("  kp: 0.8 ", "  kp: [0.8 ");
  try {
    (void)valved::load_config(p);
    FAIL();
  } catch (const valved::ConfigError& e) {
    EXPECT_GE(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos) << e.what();
  }
}

TEST_F(ConfigFixture, NegativeGainNamesLineAndKey) {
  const auto [p, line] = write_with("  kp: 0.8 ", "  kp: -1 ");
  expect_error(p, line, "control.kp", "must be > 0, got -1");
}

TEST_F(ConfigFixture, MisspeltKeyIsNamedWithASuggestion) {
  const auto [p, line] = write_with("  ko: 0.7 ", "  k0: 0.7 ");
  expect_error(p, line, "control.k0", "unknown key (did you mean 'ko'?)");
}

TEST_F(ConfigFixture, UnknownSectionIsNamed) {
  const auto [p, line] = write_with("robot:\n", "robto:\n");
  expect_error(p, line, "robto", "unknown key (did you mean 'robot'?)");
}

TEST_F(ConfigFixture, WrongTypeIsNamed) {
  const auto [p, line] = write_with("  kj: 20 ", "  kj: twenty ");
  expect_error(p, line, "control.kj", "expected a number, got 'twenty'");
}

TEST_F(ConfigFixture, QuotedNumberIsAString) {
  const auto [p, line] = write_with("  kj: 20 ", "  kj: \"20\" ");
  expect_error(p, line, "control.kj", "expected a number");
}

TEST_F(ConfigFixture, MappingWhereANumberBelongs) {
  const auto [p, line] = write_with("  kj: 20 ", "  kj: {a: 1} ");
  expect_error(p, line, "control.kj", "expected a number, got a mapping");
}

TEST_F(ConfigFixture, OutOfRangeIsNamed) {
  const auto [p, line] = write_with("\nvision:", "\nvision:\n  min_solidity: 1.5");
  expect_error(p, line + 2, "vision.min_solidity", "must be in [0, 1], got 1.5");
}

TEST_F(ConfigFixture, SpeedFloorReachesTheController) {
  const auto [p, line] = write_with("  min_speed_m_s: 0.01 ", "  min_speed_m_s: 0.2 ");
  expect_error(p, line, "control.min_speed_m_s", "must be in [0, 0.05], got 0.2");
  const auto c = valved::load_config(std::string(VALVED_SOURCE_DIR) + "/etc/valved.yaml");
  const kinematics::ControllerParams k = c.control;
  EXPECT_DOUBLE_EQ(k.min_speed_m_s, c.control.min_speed_m_s);
  EXPECT_DOUBLE_EQ(k.min_angular_speed_rad_s, c.control.min_angular_speed_rad_s);
  EXPECT_GT(k.min_angular_speed_rad_s, 0.0);
}

TEST_F(ConfigFixture, LineGainReachesTheCore) {
  const auto [p, line] = write_with("  line_kp: 3.0 ", "  line_kp: 0 ");
  expect_error(p, line, "control.line_kp", "must be in (0, 10], got 0");
  const auto c = valved::load_config(std::string(VALVED_SOURCE_DIR) + "/etc/valved.yaml");
  EXPECT_DOUBLE_EQ(valved::to_core_params(c).line_kp, c.core.line_kp);
  EXPECT_GT(c.core.line_kp, c.control.kp);  // lines track tighter than the paper's regulation
}

TEST_F(ConfigFixture, NanIsRefused) {
  const auto [p, line] = write_with("  ko: 0.7 ", "  ko: .nan ");
  expect_error(p, line, "control.ko", "expected a finite number, got '.nan'");
}

TEST_F(ConfigFixture, InfinityIsRefused) {
  const auto [p, line] = write_with("\nhand_camera:", "\ncameras:\n  head:\n    fx: .inf\nhand_camera:");
  expect_error(p, line + 3, "cameras.head.fx", "expected a finite number, got '.inf'");
}

TEST_F(ConfigFixture, HugeNumberOverflowIsRefused) {
  const auto [p, line] = write_with("  kj: 20 ", "  kj: 1e999 ");
  expect_error(p, line, "control.kj", "expected a finite number");
}

TEST_F(ConfigFixture, CannyLowAboveHighIsInconsistent) {
  const auto [p, line] = write_with("  canny_low: 100", "  canny_low: 250");
  expect_error(p, line, "vision.canny_low", "must be at most vision.canny_high (200)");
}

TEST_F(ConfigFixture, DampingBoundsOutOfOrder) {
  const auto [p, line] = write_with("  damping_min: 0.001", "  damping_min: 0.5  ");
  expect_error(p, line, "control.damping_min", "must be at most control.damping_max");
}

TEST_F(ConfigFixture, NonPositivePeriod) {
  const auto [p, line] = write_with("  period_s: 0.02", "  period_s: 0   ");
  expect_error(p, line, "control.period_s", "must be in (0, 1], got 0");
}

TEST_F(ConfigFixture, RoiBandReversed) {
  const auto [p, line] = write_with("  roi_band: [0.4, 0.6]", "  roi_band: [0.6, 0.4]");
  expect_error(p, line, "procedure.roi_band", "left edge must be below its right edge");
}

TEST_F(ConfigFixture, WrongLengthVector) {
  const auto [p, line] = write_with("  {}  ", "  left: {xyz: [0.04, 0.01], rpy: [0, 0, -1.5708]}  ");
  expect_error(p, line, "hand_camera.left.xyz", "expected 3 numbers, got 2");
}

TEST_F(ConfigFixture, ACalibratedHandCameraMountMovesThatCameraForTheControllerAndTheSimulator) {
  const valved::Config shipped = valved::load_config((dir_ / "valved.yaml").string());
  const kinematics::RobotDescription model = valved::load_robot(shipped);
  // The left camera 2 cm further along the hand's x than the model has it.
  const kinematics::Origin m = model.arm(kinematics::Side::kLeft).hand_to_camera;
  std::ostringstream mount;
  mount << "  left: {xyz: [" << m.xyz.x() + 0.02 << ", " << m.xyz.y() << ", " << m.xyz.z() << "], rpy: ["
        << m.rpy.x() << ", " << m.rpy.y() << ", " << m.rpy.z() << "]}  ";
  const auto [p, line] = write_with("  {}  ", mount.str());
  const valved::Config moved = valved::load_config(p);
  ASSERT_TRUE(moved.hand_camera.left.set);
  const kinematics::RobotDescription calibrated = valved::load_robot(moved);

  const kinematics::JointVector q = Eigen::Map<const kinematics::JointVector>(model.neutral.data());
  auto camera = [&q](const kinematics::RobotDescription& d, kinematics::Side s) {
    const kinematics::Arm arm(d.arm(s));
    kinematics::ArmData data;
    return kinematics::forward(arm, data, q, kinematics::ToolFrame::kCamera);
  };
  auto hand = [&q](const kinematics::RobotDescription& d) {
    const kinematics::Arm arm(d.arm(kinematics::Side::kLeft));
    kinematics::ArmData data;
    return kinematics::forward(arm, data, q, kinematics::ToolFrame::kHand);
  };
  const Eigen::Vector3d moved_by = camera(calibrated, kinematics::Side::kLeft).translation() -
                                   camera(model, kinematics::Side::kLeft).translation();
  EXPECT_NEAR((moved_by - 0.02 * hand(model).linear().col(0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((camera(calibrated, kinematics::Side::kRight).translation() -
               camera(model, kinematics::Side::kRight).translation())
                  .norm(),
              0.0, 1e-12);

  // The simulator's true camera moves with it (it perturbs the same nominal robot).
  const sim::Scene scene = valved::load_scene((dir_ / "scenes/paper.yaml").string(), model);
  sim::World before(model, scene, 5), after(calibrated, scene, 5);
  EXPECT_NEAR((after.true_camera(sim::CameraId::kLeftHand).translation() -
               before.true_camera(sim::CameraId::kLeftHand).translation())
                  .norm(),
              0.02, 2e-3);
}

TEST_F(ConfigFixture, ParkPosturesAreSevenJointAnglesInRadians) {
  {
    const auto [p, line] = write_with("  park_left_rad: [1.5, -0.6, 0.0, 2.0, 0.0, 1.0, 0.0]",
                                      "  park_left_rad: [1.5, -0.6, 0.0, 2.0, 0.0, 1.0]");
    expect_error(p, line, "procedure.park_left_rad", "expected 7 numbers, got 6");
  }
  {
    const auto [p, line] = write_with("  park_right_rad: [-1.5, -0.6, 0.0, 2.0, 0.0, 1.0, 0.0]",
                                      "  park_right_rad: [-1.5, -0.6, 0.0, 115, 0.0, 1.0, 0.0]");  // degrees
    expect_error(p, line, "procedure.park_right_rad[3]", "must be in [-3.2, 3.2], got 115");
  }
  const valved::Config c =
      valved::load_config(write_with("  park_right_rad: [-1.5,", "  park_right_rad: [-1.25,").first);
  EXPECT_DOUBLE_EQ(valved::to_core_params(c).machine.park_q[1][0], -1.25);
  EXPECT_DOUBLE_EQ(valved::to_core_params(c).machine.park_q[0][3], 2.0);
}

TEST_F(ConfigFixture, BadChoice) {
  const auto [p, line] = write_with("  detector: fast", "  detector: fastest");
  expect_error(p, line, "vision.detector", "expected one of fast, paper, got 'fastest'");
}

TEST_F(ConfigFixture, RtIsolateIsABoolean) {
  const auto [p, line] = write_with("  isolate: true", "  isolate: yes");
  expect_error(p, line, "rt.isolate", "expected true or false, got 'yes'");
}

TEST_F(ConfigFixture, RtIdlePollIsABoolean) {
  const auto [p, line] = write_with("  idle_poll: true", "  idle_poll: 1");
  expect_error(p, line, "rt.idle_poll", "expected true or false, got '1'");
}

TEST_F(ConfigFixture, WholeNumberRequired) {
  const auto [p, line] = write_with("\nprocedure:", "\nprocedure:\n  samples_per_estimate: 2.5");
  expect_error(p, line + 2, "procedure.samples_per_estimate", "expected a whole number");
}

TEST_F(ConfigFixture, DuplicateKey) {
  const auto [p, line] = write_with("  ko: 0.7 ", "  kp: 0.7 ");
  expect_error(p, line, "kp", "duplicate key");
}

TEST_F(ConfigFixture, MissingReferencedFile) {
  const auto [p, line] = write_with("  model: robot/baxter.yaml", "  model: robot/baxtr.yaml");
  expect_error(p, line, "robot.model", "no such file");
}

TEST_F(ConfigFixture, EmptyFile) {
  const std::string p = write_text("");
  EXPECT_THROW((void)valved::load_config(p), valved::ConfigError);
}

TEST_F(ConfigFixture, TopLevelMustBeAMapping) {
  const std::string p = write_text("- 1\n- 2\n");
  expect_error(p, 1, "", "expected a mapping, got a sequence");
}

TEST_F(ConfigFixture, RobotLowerLimitAboveUpper) {
  const fs::path robot = dir_ / "robot" / "baxter.yaml";
  std::string text = read_file(robot);
  const std::string from = "lower: -2.147, upper: 1.047";
  const auto pos = text.find(from);
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, from.size(), "lower: 1.5, upper: 1.047");
  std::ofstream(robot) << text;
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
  try {
    (void)valved::load_robot_description(robot.string());
    FAIL();
  } catch (const valved::ConfigError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.key(), "arms.left.joints[1].lower") << e.what();
    EXPECT_NE(std::string(e.what()).find("must be below upper"), std::string::npos) << e.what();
  }
}

TEST_F(ConfigFixture, CheckConfigToolExitCodes) {
  const std::string bin = std::string(VALVED_BINARY_DIR) + "/bin/valved";
  std::string out;
  EXPECT_EQ(run(bin + " --check-config " + VALVED_SOURCE_DIR + "/etc/valved.yaml", &out), 0) << out;
  EXPECT_NE(out.find("kp: 0.8"), std::string::npos) << out;

  const auto [p, line] = write_with("  kp: 0.8 ", "  kp: -1 ");
  EXPECT_EQ(run(bin + " --check-config " + p, &out), 2) << out;
  EXPECT_NE(out.find(":" + std::to_string(line) + ": control.kp"), std::string::npos) << out;

  const auto [p2, line2] = write_with("  kp: 0.8 ", "  kpp: 0.8 ");
  EXPECT_EQ(run(bin + " --check-config " + p2, &out), 2) << out;
  EXPECT_NE(out.find(":" + std::to_string(line2) + ": control.kpp: unknown key"), std::string::npos) << out;

  EXPECT_EQ(run(bin + " --bogus", &out), 2) << out;
}
