// sim::draw_scene over etc/scenes/families/plant.yaml: draws are the seed's alone, stay inside the
// family's ranges, make scenes the simulator accepts, keep only valves that pass the task check,
// and count the others.
#include "sim/scene_family.hpp"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "daemon/config/scene/family_loader.hpp"
#include "sim/scene_check.hpp"
#include "sim_fixture.hpp"

namespace {

const sim::SceneFamily& plant() {
  static const sim::SceneFamily f =
      valved::load_family(sim_test::etc("scenes/families/plant.yaml"), sim_test::robot());
  return f;
}

}  // namespace

TEST(SceneFamily, ADrawIsItsSeedsAlone) {
  const sim::FamilyDraw a = sim::draw_scene(plant(), sim_test::robot(), 17);
  const sim::FamilyDraw b = sim::draw_scene(plant(), sim_test::robot(), 17);
  ASSERT_EQ(a.scene.panels.size(), b.scene.panels.size());
  for (std::size_t p = 0; p < a.scene.panels.size(); ++p) {
    EXPECT_TRUE(a.scene.panels[p].T_base_panel.isApprox(b.scene.panels[p].T_base_panel));
    ASSERT_EQ(a.scene.panels[p].valves.size(), b.scene.panels[p].valves.size());
  }
  EXPECT_EQ(a.target, b.target);
  EXPECT_EQ(a.led_colour, b.led_colour);
  const sim::FamilyDraw c = sim::draw_scene(plant(), sim_test::robot(), 18);
  EXPECT_FALSE(c.scene.panels.front().T_base_panel.isApprox(a.scene.panels.front().T_base_panel));
}

TEST(SceneFamily, DrawsStayInTheRangesPassTheChecksAndCountWhatWasLeftOut) {
  const sim::SceneFamily& f = plant();
  sim::TaskCheckParams check = f.check;
  check.turn_rad = f.turn_rad;
  std::set<std::string> colours;
  std::set<int> panel_counts;
  int excluded = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const sim::FamilyDraw d = sim::draw_scene(f, sim_test::robot(), seed);
    const sim::Scene& s = d.scene;
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_TRUE(sim::check_scene(s, sim_test::robot()).empty());
    {
      // The robot stands clear of every panel at rest: nothing touches before anything moves.
      sim::World w(sim_test::robot(), s, seed);
      w.step(0.2);
      EXPECT_EQ(w.collision_count(), 0);
    }
    ASSERT_GE(s.panels.size(), 1u);
    ASSERT_LE(s.panels.size(), 3u);
    panel_counts.insert(static_cast<int>(s.panels.size()));
    int kept = 0;
    for (const sim::Panel& p : s.panels) {
      const Eigen::Vector3d c = p.T_base_panel.translation();
      const double az = std::atan2(c.y(), c.x());
      EXPECT_GE(az, f.panel_azimuth.lo - 0.3);  // the yaw moves nothing; the centre is drawn in range
      EXPECT_LE(az, f.panel_azimuth.hi + 0.3);
      EXPECT_NEAR(c.head<2>().norm(), 0.5 * (f.panel_distance.lo + f.panel_distance.hi),
                  0.5 * (f.panel_distance.hi - f.panel_distance.lo) + 1e-9);
      EXPECT_GE(c.z(), f.panel_height.lo - 1e-9);
      EXPECT_LE(c.z(), f.panel_height.hi + 1e-9);
      EXPECT_GE(p.valves.size(), 1u);
      EXPECT_LE(p.valves.size(), 4u);
      for (const sim::Valve& v : p.valves) {
        ++kept;
        EXPECT_LE(std::abs(v.tilt.x()), f.valve_tilt.hi + 1e-9);
        EXPECT_LE(std::abs(v.tilt.y()), f.valve_tilt.hi + 1e-9);
        EXPECT_EQ(sim::check_task(sim_test::robot(), v, p.T_base_panel * sim::panel_to_valve(v), d.direction,
                                  check),
                  sim::TaskVerdict::kOk);
      }
    }
    EXPECT_EQ(d.drawn_valves, kept + d.excluded_unreachable + d.excluded_unseen);
    excluded += d.excluded_unreachable + d.excluded_unseen;
    ASSERT_EQ(s.schedule.size(), 1u);
    EXPECT_EQ(s.schedule.front().valve, d.target);
    EXPECT_GE(d.target, 0);
    EXPECT_LT(d.target, sim::valve_count(s));
    EXPECT_EQ(s.schedule.front().direction, d.direction);
    EXPECT_GE(s.leds.placement_error, f.placement_error.lo);
    EXPECT_LE(s.leds.placement_error, f.placement_error.hi);
    EXPECT_GE(s.conditions.haze, f.haze.lo);
    EXPECT_LE(s.conditions.haze, f.haze.hi);
    colours.insert(d.led_colour);
  }
  EXPECT_GE(colours.size(), 3u) << "twelve draws of four colours";
  EXPECT_GE(panel_counts.size(), 2u);
  EXPECT_GT(excluded, 0) << "plant's ranges reach past the arms and the head's view";
}
