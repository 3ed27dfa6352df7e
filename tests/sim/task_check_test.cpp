// sim::check_task: the scene family's exclusion test, on valves whose fate is plain from the
// geometry (straight ahead within reach, too far, facing away, above the head's view) and on
// the turn itself (a quarter turn fits the last joint's range, three full turns do not).
#include "sim/task_check.hpp"

#include <gtest/gtest.h>

#include "sim_fixture.hpp"

namespace {

// A wheel at p facing the robot (its axis towards -x, tilted down by `tilt` about its own x).
Eigen::Isometry3d facing_robot(const Eigen::Vector3d& p, double tilt = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // z = -x_base (towards the robot), y = up, x = y cross z.
  T.linear().col(2) = -Eigen::Vector3d::UnitX();
  T.linear().col(1) = Eigen::Vector3d::UnitZ();
  T.linear().col(0) = T.linear().col(1).cross(T.linear().col(2));
  T.translation() = p;
  return T * Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX());
}

sim::Valve wheel() {
  sim::Valve v;
  v.name = "v";
  v.leds = sim::nominal_leds(v, sim::LedSpec{});
  return v;
}

sim::TaskCheckParams params() {
  return {};  // the procedure's defaults: 0.15 m standoff, 35 mm in, a quarter turn
}

}  // namespace

TEST(TaskCheck, AValveAheadWithinReachPassesAndOneArmDoesTheWholeJob) {
  const Eigen::Isometry3d T = facing_robot({0.80, 0.25, 0.15});
  EXPECT_EQ(sim::check_task(sim_test::robot(), wheel(), T, kinematics::Direction::kClockwise, params()),
            sim::TaskVerdict::kOk);
  EXPECT_TRUE(sim::task_reachable(sim_test::robot(), kinematics::Side::kLeft, wheel(), T,
                                  kinematics::Direction::kCounterClockwise, params()));
  EXPECT_TRUE(sim::head_sees(sim_test::robot(), wheel(), T, params()));
}

TEST(TaskCheck, EveryValveOfThePapersPanelsPasses) {
  const sim::Scene& s = sim_test::paper();
  for (const sim::Panel& p : s.panels) {
    for (const sim::Valve& v : p.valves) {
      for (const auto d : {kinematics::Direction::kClockwise, kinematics::Direction::kCounterClockwise}) {
        EXPECT_EQ(sim::check_task(sim_test::robot(), v, p.T_base_panel * sim::panel_to_valve(v), d, params()),
                  sim::TaskVerdict::kOk)
            << p.name << "/" << v.name << " " << kinematics::to_string(d);
      }
    }
  }
}

TEST(TaskCheck, AValveBeyondBothArmsIsUnreachableThoughTheHeadSeesIt) {
  const Eigen::Isometry3d T = facing_robot({1.40, 0.0, 0.15});
  EXPECT_TRUE(sim::head_sees(sim_test::robot(), wheel(), T, params()));
  EXPECT_EQ(sim::check_task(sim_test::robot(), wheel(), T, kinematics::Direction::kClockwise, params()),
            sim::TaskVerdict::kUnreachable);
}

TEST(TaskCheck, TheFullTurnIsPartOfTheTask) {
  const Eigen::Isometry3d T = facing_robot({0.80, 0.25, 0.15});
  sim::TaskCheckParams p = params();
  p.turn_rad = 6.0 * M_PI;  // beyond any wrist's range: no grip turns it through
  EXPECT_FALSE(sim::task_reachable(sim_test::robot(), kinematics::Side::kLeft, wheel(), T,
                                   kinematics::Direction::kClockwise, p));
  EXPECT_FALSE(sim::task_reachable(sim_test::robot(), kinematics::Side::kRight, wheel(), T,
                                   kinematics::Direction::kClockwise, p));
  EXPECT_EQ(sim::check_task(sim_test::robot(), wheel(), T, kinematics::Direction::kClockwise, p),
            sim::TaskVerdict::kUnreachable);
}

TEST(TaskCheck, AWheelFacingAwayOrAboveTheHeadsViewIsUnseen) {
  Eigen::Isometry3d away = facing_robot({0.80, 0.0, 0.15});
  away.linear() = away.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_FALSE(sim::head_sees(sim_test::robot(), wheel(), away, params()));
  EXPECT_EQ(sim::check_task(sim_test::robot(), wheel(), away, kinematics::Direction::kClockwise, params()),
            sim::TaskVerdict::kUnseen);
  // Far above the head: out of its camera's view at every pan.
  const Eigen::Isometry3d high = facing_robot({0.80, 0.0, 2.5});
  EXPECT_FALSE(sim::head_sees(sim_test::robot(), wheel(), high, params()));
}
