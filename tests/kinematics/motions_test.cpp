// The other motions of sec. 4: head pan, straight-line approach/retreat, the last-joint turn.

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "kinematics/control_law.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/head.hpp"
#include "kinematics/joint_turn.hpp"
#include "kinematics/line_reference.hpp"
#include "test_config.hpp"
#include "test_robot.hpp"

namespace {

using kinematics::JointVector;
using kinematics::Pose;
using kinematics::Side;
using kinematics::ToolFrame;
using kinematics_test::arm;
using kinematics_test::params;
using kinematics_test::robot;

TEST(Head, CameraLooksForwardAndSlightlyDownAtZeroPanAndTurnsWithIt) {
  const kinematics::Head head(robot().head);
  const Pose c0 = head.camera_pose(0.0);
  const Eigen::Vector3d view0 = c0.linear().col(2);  // optical z
  EXPECT_GT(view0.x(), 0.95);
  EXPECT_LT(view0.z(), -0.1);  // pitched down (10.3 deg in the model)
  EXPECT_NEAR(view0.y(), 0.0, 1e-9);
  const Pose c1 = head.camera_pose(0.5);
  const Eigen::Vector3d view1 = c1.linear().col(2);
  EXPECT_NEAR(std::atan2(view1.y(), view1.x()), 0.5, 1e-9);  // positive pan looks left
  EXPECT_NEAR(c1.translation().z(), c0.translation().z(), 1e-12);
}

TEST(Head, PanStepIsRateLimitedClampedAndNeverOvershoots) {
  const kinematics::Head head(robot().head);
  double pan = 0.0;
  int steps = 0;
  kinematics::HeadPanCommand c;
  do {
    c = kinematics::head_pan_step(head, pan, 2.0, 0.4, 0.02);
    EXPECT_LE(std::abs(c.velocity_rad_s), 0.4 + 1e-12);
    EXPECT_LE(c.position_rad, head.upper());
    pan = c.position_rad;
  } while (!c.arrived && ++steps < 1000);
  EXPECT_TRUE(c.arrived);
  EXPECT_DOUBLE_EQ(pan, head.upper());  // 2.0 is past the limit: clamped
  EXPECT_NEAR(steps, head.upper() / (0.4 * 0.02), 1.5);
  EXPECT_FALSE(kinematics::head_pan_step(head, pan, std::nan(""), 0.4, 0.02).arrived);
}

TEST(LineReference, TrapezoidReachesTheEndAndItsTwistIsTheDerivative) {
  const Pose start = Pose(Eigen::Translation3d(0.7, 0.2, 0.1));
  const kinematics::LineReference line(start, Eigen::Vector3d(0, 0, -2), 0.12, 0.05, 0.1);
  EXPECT_NEAR(line.direction().z(), -1.0, 1e-15);
  EXPECT_NEAR((line.pose(line.duration_s() + 1).translation() - Eigen::Vector3d(0.7, 0.2, -0.02)).norm(), 0,
              1e-12);
  EXPECT_NEAR((line.pose(-1).translation() - start.translation()).norm(), 0, 1e-15);
  double prev = 0.0;
  for (double t = 0.0; t < line.duration_s(); t += 0.01) {
    const double d = line.distance(t);
    EXPECT_GE(d, prev - 1e-15);
    const double numeric = (line.distance(t + 1e-6) - line.distance(t - 1e-6)) / 2e-6;
    EXPECT_NEAR(-line.twist(t)[2], numeric, 1e-5) << t;
    EXPECT_LE(-line.twist(t)[2], 0.05 + 1e-12);
    prev = d;
  }
  const kinematics::LineReference back = line.reversed();
  EXPECT_NEAR((back.pose(back.duration_s()).translation() - start.translation()).norm(), 0, 1e-12);
}

TEST(LineReference, ControlLawTracksTheApproachLineWithinAMillimetre) {
  const kinematics::ControllerParams& p = params();
  const kinematics::Arm& a = arm(Side::kLeft);
  kinematics::ArmData data;
  JointVector q;
  q << 0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0;
  const Pose start = kinematics::forward(a, data, q, ToolFrame::kGripper);
  const Eigen::Vector3d dir = start.linear().col(2);  // along the gripper axis: the approach
  const kinematics::LineReference line(start, dir, 0.10, 0.05);
  double worst = 0.0;
  for (double t = 0.0; t < line.duration_s() + 3.0; t += p.period_s) {
    const auto s = kinematics::control_step(a, data, p, q, line.pose(t), ToolFrame::kGripper, line.twist(t));
    worst = std::max(worst, s.position_error_m);
    q += s.qdot * p.period_s;
  }
  const Pose end = kinematics::forward(a, data, q, ToolFrame::kGripper);
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT((end.translation() - (start.translation() + 0.10 * dir)).norm(), 1e-3);
}

// Baxter's joints follow a velocity command with a lag: the tracked line lags behind its
// reference, |e| grows, and lambda = |e|/w of eq. (12) climbs to its cap. A cap of 0.05 then damps
// the arm's weaker directions and bends the line sideways by centimetres; the line cap of 0.01
// (control.line_damping_max) keeps it within a few millimetres (what is left is the lag itself:
// the joint velocities a straight line needs keep changing, and the arm follows them late).
double lateral_deviation_with_lag(double damping_max) {
  kinematics::ControllerParams p = params();
  p.damping_max = damping_max;
  const kinematics::Arm& a = arm(Side::kLeft);
  kinematics::ArmData data;
  JointVector q;
  q << -0.133, -2.001, -1.191, 2.343, 0.835, 0.689, -1.283;  // the left arm aligned on a tilted valve
  const Pose start = kinematics::forward(a, data, q, ToolFrame::kGripper);
  const Eigen::Vector3d dir = start.linear().col(2);
  const kinematics::LineReference line(start, dir, 0.17, 0.05);
  JointVector v = JointVector::Zero();
  const double lag = 1.0 - std::exp(-p.period_s / 0.05);  // first-order, tau = 50 ms
  double worst = 0.0;
  for (double t = 0.0; t < line.duration_s() + 2.0; t += p.period_s) {
    const auto s = kinematics::control_step(a, data, p, q, line.pose(t), ToolFrame::kGripper, line.twist(t));
    v += (s.qdot - v) * lag;
    q += v * p.period_s;
    const Eigen::Vector3d off =
        kinematics::forward(a, data, q, ToolFrame::kGripper).translation() - start.translation();
    worst = std::max(worst, (off - off.dot(dir) * dir).norm());
  }
  return worst;
}

TEST(LineReference, ALaggingArmStaysOnTheLineWithTheLineDampingCap) {
  const double straight = lateral_deviation_with_lag(0.01);
  const double bent = lateral_deviation_with_lag(0.05);
  std::printf("lateral deviation with a 50 ms lag: cap 0.01 %.2f mm, cap 0.05 %.2f mm\n", 1e3 * straight,
              1e3 * bent);
  EXPECT_LT(straight, 4e-3);
  EXPECT_GT(bent, 3.0 * straight);
}

TEST(JointTurn, ClockwiseIsPositiveAboutTheToolAxisAndOnlyTheLastJointMoves) {
  const kinematics::ControllerParams& p = params();
  const kinematics::Arm& a = arm(Side::kRight);
  kinematics::ArmData data;
  JointVector q;
  q << 0.1, -0.5, 0.2, 1.0, -0.1, 1.0, 0.3;
  const Pose before = kinematics::forward(a, data, q, ToolFrame::kGripper);
  const auto plan = kinematics::plan_turn(a, p, q, M_PI / 2, kinematics::Direction::kClockwise);
  EXPECT_TRUE(plan.complete);
  EXPECT_NEAR(plan.angle_rad, M_PI / 2, 1e-12);
  int k = 0;
  while (!kinematics::turn_done(q, plan, 1e-12) && ++k < 1000) {
    const JointVector v = kinematics::turn_step(a, p, q, plan, 0.5, 3.0);
    EXPECT_TRUE(v.head<6>().isZero());
    EXPECT_LE(std::abs(v[6]), 0.5 + 1e-12);
    q += v * p.period_s;
  }
  EXPECT_TRUE(kinematics::turn_done(q, plan, 1e-9));
  const Pose after = kinematics::forward(a, data, q, ToolFrame::kGripper);
  EXPECT_NEAR((after.translation() - before.translation()).norm(), 0.0, 1e-9);  // gripper stays in the wheel
  // The rotation seen from behind the tool, looking along +z, is clockwise: +pi/2 about +z.
  const Eigen::AngleAxisd turn(before.linear().transpose() * after.linear());
  EXPECT_NEAR(turn.angle(), M_PI / 2, 1e-9);
  EXPECT_NEAR(turn.axis().z(), 1.0, 1e-9);
}

TEST(JointTurn, AnAccelerationLimitedCommandStopsOnTheTarget) {
  // The core ramps every command (control.joint_accel_limit): the turn must brake early enough
  // for the ramp to follow, or w2 circles its target and the turn is never done.
  const kinematics::ControllerParams& p = params();
  const kinematics::Arm& a = arm(Side::kLeft);
  const double accel = 6.0;
  JointVector q;
  q << 0.1, -0.5, 0.2, 1.0, -0.1, 1.0, -1.15;
  const auto plan = kinematics::plan_turn(a, p, q, 1.576, kinematics::Direction::kClockwise);
  double v = 0.0;
  int done_at = -1;
  for (int k = 0; k < 1000; ++k) {
    const double cmd = kinematics::turn_step(a, p, q, plan, 0.5, 0.5 * accel)[6];
    v += std::clamp(cmd - v, -accel * p.period_s, accel * p.period_s);
    q[6] += v * p.period_s;
    if (done_at < 0 && kinematics::turn_done(q, plan, 2e-3)) done_at = k;
    if (done_at >= 0) {
      EXPECT_LE(std::abs(q[6] - plan.target_rad), 2e-3) << "left the target at tick " << k;
    }
  }
  ASSERT_GE(done_at, 0);
  EXPECT_LT(done_at * p.period_s, 1.576 / 0.5 + 1.0);  // braking costs well under a second
}

TEST(JointTurn, LimitsCutTheTurnShortAndSaySo) {
  const kinematics::ControllerParams& p = params();
  const kinematics::Arm& a = arm(Side::kLeft);
  JointVector q = JointVector::Zero();
  q[6] = 2.5;
  const auto plan = kinematics::plan_turn(a, p, q, M_PI / 2, kinematics::Direction::kClockwise);
  EXPECT_FALSE(plan.complete);
  EXPECT_NEAR(plan.target_rad, a.upper()[6] - p.joint_limit_margin, 1e-12);
  const auto ccw = kinematics::plan_turn(a, p, q, M_PI / 2, kinematics::Direction::kCounterClockwise);
  EXPECT_TRUE(ccw.complete);
  EXPECT_NEAR(ccw.target_rad, 2.5 - M_PI / 2, 1e-12);
}

}  // namespace
