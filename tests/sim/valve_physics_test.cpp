#include "sim/valve_physics.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "sim_fixture.hpp"

namespace {

constexpr double kDeg = M_PI / 180.0;

// Gripper pose in the valve frame: pointing into the wheel (z_g = -z_valve), fingers spread
// along `roll` in the wheel plane, endpoint at (x, y, z).
Eigen::Isometry3d gripper_at(double roll, double z, double x = 0.0, double y = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d zg(0.0, 0.0, -1.0), yg(std::cos(roll), std::sin(roll), 0.0);
  T.linear().col(0) = yg.cross(zg);
  T.linear().col(1) = yg;
  T.linear().col(2) = zg;
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

struct Scripted {
  sim::Valve valve;
  sim::GripperGeometry g;
  double angle = 0.0;
  sim::TouchState state;
  int collisions = 0;
  bool spoke_hit = false, rim_hit = false, hub_hit = false;

  Scripted() {
    valve.leds = sim::nominal_leds(valve, sim::LedSpec{});
    g = sim::GripperGeometry::from(sim_test::robot(), sim::RobotSim{});
  }
  void at(const Eigen::Isometry3d& T) {
    const sim::WheelTouch w = sim::touch_wheel(valve, g, T, angle, state);
    collisions += w.count;
    for (int i = 0; i < w.count; ++i) {
      spoke_hit |= w.contacts[i].obstacle == sim::Obstacle::kSpoke;
      rim_hit |= w.contacts[i].obstacle == sim::Obstacle::kRim;
      hub_hit |= w.contacts[i].obstacle == sim::Obstacle::kHub;
    }
  }
  // Straight in along the axis, 1 mm per step, from 15 cm out to `z_end`.
  void enter(double roll, double z_end, double x = 0.0, double y = 0.0) {
    for (double z = 0.15; z >= z_end - 1e-12; z -= 0.001) at(gripper_at(roll, z, x, y));
  }
  void roll(double from, double to, double z) {
    const int n = static_cast<int>(std::ceil(std::abs(to - from) / (0.5 * kDeg)));
    for (int i = 1; i <= n; ++i) at(gripper_at(from + (to - from) * i / n, z));
  }
};

TEST(ValvePhysics, FingersBetweenTheSpokesTurnTheWheelByTheRollPastContact) {
  Scripted s;
  s.enter(45 * kDeg, -0.02);
  EXPECT_EQ(s.collisions, 0);
  EXPECT_TRUE(s.state.fingers_inside);
  EXPECT_EQ(s.angle, 0.0);
  s.roll(45 * kDeg, -75 * kDeg, -0.02);
  // The finger (centre 23.25 mm out, 6 mm radius) meets the 4 mm spoke when its centre is
  // asin(10 / 23.25) from the spoke: the first 19.53 deg of roll are free, the rest pushes.
  const double rho = s.g.finger_width + 0.5 * s.g.finger_thickness;
  const double free = 45 * kDeg - std::asin((0.5 * s.g.finger_thickness + 0.5 * s.valve.spoke_width) / rho);
  EXPECT_NEAR(s.angle, -(120 * kDeg - free), 0.3 * kDeg);
  EXPECT_EQ(s.collisions, 0);
  // Rolling back leaves the spoke behind: the wheel stays.
  const double turned = s.angle;
  s.roll(-75 * kDeg, -50 * kDeg, -0.02);
  EXPECT_NEAR(s.angle, turned, 1e-9);
  EXPECT_EQ(s.collisions, 0);
}

TEST(ValvePhysics, CounterClockwiseRollTurnsTheWheelCounterClockwise) {
  Scripted s;
  s.enter(45 * kDeg, -0.015);
  s.roll(45 * kDeg, 180 * kDeg, -0.015);
  EXPECT_GT(s.angle, 100 * kDeg);
  EXPECT_EQ(s.collisions, 0);
}

TEST(ValvePhysics, FingersAimedAtASpokeCollideAndDoNotTurnTheWheel) {
  Scripted s;
  s.enter(3 * kDeg, -0.02);  // the fingers land on the spokes at 0 and 180 deg
  EXPECT_TRUE(s.spoke_hit);
  EXPECT_GT(s.collisions, 0);
  const double before = s.angle;
  s.roll(3 * kDeg, -60 * kDeg, -0.02);
  EXPECT_NEAR(s.angle, before, 1e-9);
  EXPECT_NEAR(before, 0.0, 1e-9);
}

TEST(ValvePhysics, OffCentreGripperHitsTheRim) {
  Scripted s;
  // 30 mm along the spread: the outer finger face reaches 59 mm, the rim starts at 51 mm.
  s.enter(45 * kDeg, -0.02, 0.03 * std::cos(45 * kDeg), 0.03 * std::sin(45 * kDeg));
  EXPECT_TRUE(s.rim_hit);
  EXPECT_FALSE(s.state.fingers_inside);
}

TEST(ValvePhysics, GripperOffsetTowardsTheHubHitsIt) {
  Scripted s;
  // 8 mm along the spread: one inner finger face at 9.25 mm, the hub is 10 mm.
  s.enter(45 * kDeg, -0.02, 0.008 * std::cos(45 * kDeg), 0.008 * std::sin(45 * kDeg));
  EXPECT_TRUE(s.hub_hit);
  EXPECT_FALSE(s.rim_hit);
}

TEST(ValvePhysics, SmallOffsetWithinTheClearanceIsFree) {
  Scripted s;
  s.enter(45 * kDeg, -0.02, 0.004, -0.003);
  EXPECT_EQ(s.collisions, 0);
  EXPECT_TRUE(s.state.fingers_inside);
}

TEST(ValvePhysics, ReachingThroughToThePanelTouchesIt) {
  sim::Panel panel;
  panel.width = panel.height = 0.4;
  const sim::GripperGeometry g = sim::GripperGeometry::from(sim_test::robot(), sim::RobotSim{});
  std::array<sim::Contact, sim::kGripperParts> c;
  // Panel frame: face at z = 0; the gripper points at it (z_g = -z_panel).
  EXPECT_EQ(sim::touch_panel(panel, g, gripper_at(0.3, 0.02), c), 0);
  const int n = sim::touch_panel(panel, g, gripper_at(0.3, 0.003), c);
  ASSERT_EQ(n, 2);  // both fingertips, not the palm
  EXPECT_EQ(c[0].obstacle, sim::Obstacle::kPanel);
  EXPECT_NEAR(c[0].depth, 0.003, 1e-4);
  // Beside the panel: nothing.
  EXPECT_EQ(sim::touch_panel(panel, g, gripper_at(0.3, 0.003, 0.5, 0.0), c), 0);
}

}  // namespace
