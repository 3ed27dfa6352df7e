#include "daemon/config/scene/scene_loader.hpp"

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "daemon/config/config_error.hpp"
#include "sim/randomize_scene.hpp"
#include "sim/scene_check.hpp"
#include "sim_fixture.hpp"

namespace {

std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  if (pos == std::string::npos) return -1;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

// paper.yaml with `from` replaced by `to`; expects a ConfigError at the line of `to`, `key`,
// with `words` in its message.
void expect_error(const std::string& from, const std::string& to, const std::string& key,
                  const std::string& words, const std::string& name, const std::string& line_at = "") {
  std::string text = read(sim_test::etc("scenes/paper.yaml"));
  const auto pos = text.find(from);
  ASSERT_NE(pos, std::string::npos) << from;
  text.replace(pos, from.size(), to);
  const std::string path = std::string(VALVED_BINARY_DIR) + "/sim_bad_" + name + ".yaml";
  std::ofstream(path) << text;
  try {
    (void)valved::load_scene(path, sim_test::robot());
    FAIL() << name << ": loaded";
  } catch (const valved::ConfigError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), line_of(text, line_at.empty() ? to : line_at)) << e.what();
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(path + ":" + std::to_string(e.line()) + ": " + key + ": ", 0), 0u)
        << e.what();
  }
}

TEST(SceneLoader, LoadsThePaperSetup) {
  const sim::Scene& s = sim_test::paper();
  ASSERT_EQ(s.panels.size(), 2u);
  EXPECT_EQ(sim::valve_count(s), 8);
  for (const sim::Panel& p : s.panels) {
    // Facing the robot: the face's normal points back towards the base.
    EXPECT_LT(p.T_base_panel.linear().col(2).dot(p.T_base_panel.translation()), 0.0);
    for (const sim::Valve& v : p.valves) {
      EXPECT_DOUBLE_EQ(v.rim_radius, 0.055);
      for (const auto& led : v.leds) EXPECT_NEAR(std::hypot(led.x(), led.y()), 0.050, 1e-12);
    }
  }
  EXPECT_EQ(s.schedule.size(), 4u);
  EXPECT_EQ(s.schedule[0].valve, sim::valve_index(s, "left/b"));
  EXPECT_EQ(s.schedule[1].direction, kinematics::Direction::kCounterClockwise);
  EXPECT_TRUE(sim::check_scene(s, sim_test::robot()).empty());
}

TEST(SceneLoader, LoadsTheHarshScene) {
  const sim::Scene s = valved::load_scene(sim_test::etc("scenes/harsh.yaml"), sim_test::robot());
  EXPECT_GT(s.conditions.haze, 0.0);
  EXPECT_GT(s.leds.placement_error, sim_test::paper().leds.placement_error);
}

TEST(SceneLoader, RandomizedTrialsStayValidAndDifferPerSeed) {
  const sim::Scene& s = sim_test::paper();
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const sim::Scene r = sim::randomize_scene(s, seed);
    const auto issues = sim::check_scene(r, sim_test::robot());
    EXPECT_TRUE(issues.empty()) << "seed " << seed << ": " << (issues.empty() ? "" : issues[0].what);
    const sim::Valve& a = s.panels[0].valves[1];
    const sim::Valve& b = r.panels[0].valves[1];
    EXPECT_LE((a.at_panel - b.at_panel).cwiseAbs().maxCoeff(), s.randomize.valve_position + 1e-12);
    EXPECT_LE((a.tilt - b.tilt).cwiseAbs().maxCoeff(), s.randomize.valve_tilt + 1e-12);
    EXPECT_GT((a.leds[0] - b.leds[0]).norm(), 0.0) << "seed " << seed;
  }
  const sim::Scene x = sim::randomize_scene(s, 5), y = sim::randomize_scene(s, 5);
  EXPECT_EQ(x.panels[1].valves[2].leds[3], y.panels[1].valves[2].leds[3]);
  EXPECT_EQ(x.panels[1].T_base_panel.matrix(), y.panels[1].T_base_panel.matrix());
}

TEST(SceneLoader, CameraLatencyIsReadAndItsOrderChecked) {
  const sim::Scene s = valved::load_scene(sim_test::etc("scenes/paper.yaml"), sim_test::robot());
  EXPECT_GT(s.latency.min_s, 0.0);
  EXPECT_GT(s.latency.median_s, s.latency.min_s);
  EXPECT_GT(s.latency.p95_s, s.latency.median_s);
  expect_error("  median_s: 0.040", "  median_s: 0.010", "camera_latency.median_s", "min_s", "latency");
}

TEST(SceneLoader, UnknownKeyIsNamed) {
  expect_error("  intensity: 1.0\n  placement_error", "  intensity: 1.0\n  colour: red\n  placement_error",
               "leds.colour", "colour", "unknown", "colour: red");
}

TEST(SceneLoader, NanIsRefused) {
  expect_error("{name: c, at: [-0.14, -0.11], tilt_deg: [-20, 25]",
               "{name: c, at: [-0.14, -0.11], tilt_deg: [nan, 25]", "panels[0].valves[2].tilt_deg[0]",
               "finite", "nan");
}

TEST(SceneLoader, OverlappingValvesAreRefused) {
  expect_error("{name: b, at: [0.14, 0.11], tilt_deg: [-30, 0]",
               "{name: b, at: [-0.06, 0.11], tilt_deg: [-30, 0]", "panels[0].valves[1].at", "overlaps left/a",
               "overlap");
}

TEST(SceneLoader, LedOffItsWheelIsRefused) {
  expect_error(
      "{name: d, at: [0.14, -0.11], tilt_deg: [-40, -15], spoke_deg: 10}",
      "{name: d, at: [0.14, -0.11], tilt_deg: [-40, -15], spoke_deg: 10, led_offsets: [[0, 0], [0, 0.04], "
      "[0, 0], [0, 0]]}",
      "panels[0].valves[3].led_offsets", "off its wheel", "led");
}

TEST(SceneLoader, ValveOutOfReachOfBothArmsIsRefused) {
  expect_error("    position: [0.737, -0.516, 0.15]", "    position: [1.9, -1.2, 0.15]",
               "panels[1].valves[0].at", "out of reach of both arms", "reach",
               "{name: a, at: [-0.14, 0.11], tilt_deg: [-15, 20]");
}

TEST(SceneLoader, ValveFacingAwayIsOutOfReach) {
  expect_error("    normal: [-0.819, 0.574, 0.0]", "    normal: [0.819, -0.574, 0.0]",
               "panels[1].valves[0].at", "out of reach", "away",
               "{name: a, at: [-0.14, 0.11], tilt_deg: [-15, 20]");
}

TEST(SceneLoader, UnknownScheduledValveIsNamed) {
  expect_error("valve: right/a,", "valve: right/z,", "schedule[3].valve", "no valve named 'right/z'",
               "schedule");
}

}  // namespace
