// valved::load_family: the shipped plant family loads as documented, and every bad value in a
// family file is a ConfigError naming file, line and key.
#include "daemon/config/scene/family_loader.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "daemon/config/config_error.hpp"
#include "sim_fixture.hpp"

namespace {

std::string plant_text() {
  std::ifstream f(sim_test::etc("scenes/families/plant.yaml"));
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// plant.yaml with `from` replaced by `to`, in the build tree (its base made absolute).
std::string plant_variant() {
  std::string text = plant_text();
  const std::string base = "base: ../paper.yaml";
  text.replace(text.find(base), base.size(), "base: " + sim_test::etc("scenes/paper.yaml"));
  return text;
}

std::string write_variant(const std::string& from, const std::string& to, const std::string& name) {
  std::string text = plant_variant();
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  const std::string path = std::string(VALVED_BINARY_DIR) + "/family_bad_" + name + ".yaml";
  std::ofstream(path) << text;
  return path;
}

void expect_error(const std::string& from, const std::string& to, const std::string& key,
                  const std::string& words, const std::string& name) {
  const std::string path = write_variant(from, to, name);
  std::string text = plant_variant();
  text.replace(text.find(from), from.size(), to);
  const int line =
      1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(text.find(to)), '\n'));
  try {
    (void)valved::load_family(path, sim_test::robot());
    ADD_FAILURE() << name << ": loaded";
  } catch (const valved::ConfigError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace

TEST(FamilyLoader, LoadsThePlantFamily) {
  const sim::SceneFamily f =
      valved::load_family(sim_test::etc("scenes/families/plant.yaml"), sim_test::robot());
  EXPECT_EQ(f.name, "plant");
  EXPECT_EQ(f.panel_count.lo, 1);
  EXPECT_EQ(f.panel_count.hi, 3);
  EXPECT_NEAR(f.panel_azimuth.lo, -70.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(f.panel_height.hi, 0.35, 1e-12);
  EXPECT_NEAR(f.valve_tilt.hi, 40.0 * M_PI / 180.0, 1e-12);
  ASSERT_EQ(f.led_colours.size(), 4u);
  EXPECT_EQ(f.led_colours[1].name, "red");
  EXPECT_NEAR(f.placement_error.hi, 0.003, 1e-12);
  EXPECT_NEAR(f.model_error_scale.hi, 1.5, 1e-12);
  EXPECT_EQ(f.base.name, "paper");  // the base scene, relative to the family file
}

TEST(FamilyLoader, BadValuesNameFileLineAndKey) {
  expect_error("count: [1, 3]", "count: [3, 1]", "panels.count", "lo <= hi", "order");
  expect_error("count: [1, 3]", "count: [1, 2.5]", "panels.count", "whole numbers", "whole");
  expect_error("colours: [green, red, white, amber]", "colours: [green, blue]", "leds.colours",
               "unknown LED colour 'blue'", "colour");
  expect_error("haze: [0, 0.2]", "haze: [0, 2]", "conditions.haze[1]", "in [0, 0.9]", "range");
  expect_error("gap: 0.05", "gapp: 0.05", "panels.gapp", "", "unknown");
  expect_error("base: " + sim_test::etc("scenes/paper.yaml"), "base: nowhere.yaml", "base",
               "the base scene does not load", "base");
}
