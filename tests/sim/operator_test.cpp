// A scripted trial end to end in the World: the arm enters a wheel, turns it with the last
// joint, withdraws to where it started; the operator's events and the judge's verdict follow.
#include <cmath>

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "kinematics/jacobian.hpp"
#include "sim/trial.hpp"
#include "sim/world.hpp"
#include "sim_fixture.hpp"

namespace {

using kinematics::Side;
using kinematics::ToolFrame;
using sim::JointVector;

constexpr double kDeg = M_PI / 180.0;

// The valve frame that puts the left gripper's endpoint `depth` past the wheel's mid-plane,
// `out` further back along its axis, with the fingers `roll` from the first spoke.
Eigen::Isometry3d valve_for(const Eigen::Isometry3d& T_base_gripper, double depth, double out, double roll) {
  const Eigen::Vector3d zg = T_base_gripper.linear().col(2), yg = T_base_gripper.linear().col(1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d zv = -zg;
  const Eigen::Vector3d xv = Eigen::AngleAxisd(-roll, zv) * yg;
  T.linear().col(0) = xv;
  T.linear().col(1) = zv.cross(xv);
  T.linear().col(2) = zv;
  T.translation() = T_base_gripper.translation() + (out - depth) * zg;
  return T;
}

// Resolved-rate motion of the gripper to a pose (true model == nominal here: zero errors).
void move_to(sim::World& w, Side side, const Eigen::Isometry3d& target, double seconds) {
  const kinematics::Arm arm(sim_test::robot().arm(side));
  kinematics::ArmData data;
  for (double t = 0.0; t < seconds; t += 0.01) {
    const JointVector q = w.read_arm(side).position;
    const kinematics::Jacobian& J = kinematics::jacobian(arm, data, q, ToolFrame::kGripper);
    const Eigen::Isometry3d T = data.tool;
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = 2.0 * (target.translation() - T.translation());
    const Eigen::AngleAxisd r(target.linear() * T.linear().transpose());
    e.tail<3>() = 2.0 * r.angle() * r.axis();
    const Eigen::Matrix<double, 6, 6> JJt =
        J * J.transpose() + 1e-4 * Eigen::Matrix<double, 6, 6>::Identity();
    const JointVector qdot = J.transpose() * JJt.ldlt().solve(e);
    w.set_arm_velocity(side, qdot);
    w.step(0.01);
  }
}

void turn_last_joint(sim::World& w, Side side, double speed, int valve, double until_angle) {
  for (int i = 0; i < 2000 && std::abs(w.valve(valve).angle) < std::abs(until_angle); ++i) {
    JointVector cmd = JointVector::Zero();
    cmd[6] = speed;
    w.set_arm_velocity(side, cmd);
    w.step(0.01);
  }
  w.set_arm_velocity(side, JointVector::Zero());
  w.step(0.3);
}

struct Trial {
  sim::Scene scene;
  Eigen::Isometry3d T_start = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_in = Eigen::Isometry3d::Identity();
};

Trial make_trial(double roll, kinematics::Direction dir) {
  // Where the left gripper is at the neutral posture: the valve goes 8 cm beyond it.
  sim::World probe(sim_test::robot(), sim_test::single_valve(Eigen::Isometry3d::Identity()), 1);
  const Eigen::Isometry3d T_g = probe.true_pose(Side::kLeft, ToolFrame::kGripper);
  Trial t;
  t.scene = sim_test::single_valve(valve_for(T_g, 0.02, 0.08, roll));
  sim::OperatorCommand c;
  c.valve = 0;
  c.direction = dir;
  c.angle = 90 * kDeg;
  t.scene.schedule.push_back(c);
  t.T_start = T_g;
  t.T_in = T_g;
  t.T_in.translation() += 0.08 * T_g.linear().col(2);
  return t;
}

TEST(ScriptedTrial, EnterTurnWithdrawSucceeds) {
  const Trial t = make_trial(45 * kDeg, kinematics::Direction::kClockwise);
  sim::World w(sim_test::robot(), t.scene, 4);
  sim::OperatorEvent e;
  ASSERT_TRUE(w.poll_event(e));
  EXPECT_EQ(e.kind, sim::OperatorEvent::Kind::kLit);
  EXPECT_TRUE(w.valve(0).lit);
  const Eigen::Vector3d p_look = w.true_pose(Side::kLeft, ToolFrame::kHand).translation();

  move_to(w, Side::kLeft, t.T_in, 3.0);
  const Eigen::Isometry3d T_now = w.true_pose(Side::kLeft, ToolFrame::kGripper);
  ASSERT_LT((T_now.translation() - t.T_in.translation()).norm(), 1e-3)
      << T_now.translation().transpose() << " vs " << t.T_in.translation().transpose();
  ASSERT_TRUE(w.valve(0).fingers_inside[0]);
  ASSERT_EQ(w.collision_count(), 0);
  // Positive w2 turns the gripper about its own z, i.e. about -z of the valve: clockwise.
  turn_last_joint(w, Side::kLeft, 0.6, 0, 90 * kDeg);
  EXPECT_LT(w.valve(0).angle, -85 * kDeg);
  EXPECT_EQ(w.collision_count(), 0);
  EXPECT_TRUE(w.valve(0).lit);  // fingers still in: not done yet

  // Back out along the line, with the wrist as it now is.
  Eigen::Isometry3d back = w.true_pose(Side::kLeft, ToolFrame::kGripper);
  back.translation() = t.T_start.translation();
  move_to(w, Side::kLeft, back, 3.0);
  ASSERT_TRUE(w.poll_event(e));
  EXPECT_EQ(e.kind, sim::OperatorEvent::Kind::kDone);
  EXPECT_FALSE(w.valve(0).lit);

  w.set_arm_velocity(Side::kLeft, JointVector::Zero());
  w.step(0.5);
  const sim::TrialVerdict v = sim::judge_trial(w, 0, Side::kLeft, p_look);
  EXPECT_TRUE(v.success) << v.reason;
  for (const sim::Collision& c : w.collisions()) {
    ADD_FAILURE() << "collision at " << c.time_s << " s: " << sim::to_string(c.part) << " with "
                  << sim::to_string(c.obstacle) << ", " << 1e3 * c.depth << " mm";
  }
  EXPECT_NEAR(v.turned_angle, -90 * kDeg, w.scene().angle_tolerance);
  EXPECT_EQ(w.collision_count(), 0);
}

TEST(ScriptedTrial, AContactOnTheWayBackAfterTheTurnFailsTheTrial) {
  const Trial t = make_trial(45 * kDeg, kinematics::Direction::kClockwise);
  sim::World w(sim_test::robot(), t.scene, 4);
  const Eigen::Vector3d p_look = w.true_pose(Side::kLeft, ToolFrame::kHand).translation();
  move_to(w, Side::kLeft, t.T_in, 3.0);
  turn_last_joint(w, Side::kLeft, 0.6, 0, 90 * kDeg);
  Eigen::Isometry3d back = w.true_pose(Side::kLeft, ToolFrame::kGripper);
  back.translation() = t.T_start.translation();
  move_to(w, Side::kLeft, back, 3.0);
  ASSERT_TRUE(w.commands()[0].done);  // turned as asked: the operator has switched it off
  ASSERT_EQ(w.collision_count(), 0);

  // On the way back the palm brushes the rim: the wheel was turned, the trial still fails.
  Eigen::Isometry3d brush = back;
  brush.translation() += 0.06 * back.linear().col(2) + 0.055 * back.linear().col(0);
  move_to(w, Side::kLeft, brush, 2.0);
  ASSERT_GT(w.collision_count(), 0);
  move_to(w, Side::kLeft, back, 3.0);
  w.set_arm_velocity(Side::kLeft, JointVector::Zero());
  w.step(0.5);
  const sim::TrialVerdict v = sim::judge_trial(w, 0, Side::kLeft, p_look);
  EXPECT_TRUE(v.turned);
  EXPECT_TRUE(v.returned);
  EXPECT_FALSE(v.collision_free);
  EXPECT_FALSE(v.success);
  EXPECT_TRUE(v.collision_after_turn);
  EXPECT_GT(v.first_collision_s, w.commands()[0].ended_at_s);

  // A window that starts after the contact (the next command's) does not see it.
  sim::TrialCriteria later;
  later.window_start_s = w.time();
  EXPECT_TRUE(sim::judge_trial(w, 0, Side::kLeft, p_look, later).collision_free);
}

TEST(ScriptedTrial, TurningTheWrongWayFails) {
  const Trial t = make_trial(45 * kDeg, kinematics::Direction::kCounterClockwise);
  sim::World w(sim_test::robot(), t.scene, 4);
  const Eigen::Vector3d p_look = w.true_pose(Side::kLeft, ToolFrame::kHand).translation();
  move_to(w, Side::kLeft, t.T_in, 3.0);
  turn_last_joint(w, Side::kLeft, 0.6, 0, 90 * kDeg);
  const sim::TrialVerdict v = sim::judge_trial(w, 0, Side::kLeft, p_look);
  EXPECT_FALSE(v.success);
  EXPECT_FALSE(v.right_direction);
  EXPECT_FALSE(v.returned);
  EXPECT_TRUE(w.valve(0).lit);
}

TEST(ScriptedTrial, EnteringOnASpokeCollidesAndDoesNotTurn) {
  const Trial t = make_trial(0.0, kinematics::Direction::kClockwise);
  sim::World w(sim_test::robot(), t.scene, 4);
  const Eigen::Vector3d p_look = w.true_pose(Side::kLeft, ToolFrame::kHand).translation();
  move_to(w, Side::kLeft, t.T_in, 3.0);
  ASSERT_GT(w.collision_count(), 0);
  bool spoke = false;
  for (const sim::Collision& c : w.collisions()) spoke |= c.obstacle == sim::Obstacle::kSpoke;
  EXPECT_TRUE(spoke);
  turn_last_joint(w, Side::kLeft, 0.6, 0, 90 * kDeg);
  EXPECT_NEAR(w.valve(0).angle, 0.0, 1e-9);
  const sim::TrialVerdict v = sim::judge_trial(w, 0, Side::kLeft, p_look);
  EXPECT_FALSE(v.success);
  EXPECT_FALSE(v.collision_free);
}

TEST(Operator, LightsOneValveAtATimeByPriorityAndTimesOut) {
  sim::Scene s = sim_test::paper();
  s.schedule.clear();
  sim::OperatorCommand a, b, c;
  a.valve = 1, a.priority = 2, a.timeout_s = 1.0;
  b.valve = 5, b.priority = 1, b.timeout_s = 1.0;
  c.valve = 2, c.priority = 0, c.at_s = 5.0;
  s.schedule = {a, b, c};
  sim::World w(sim_test::robot(), s, 1);
  sim::OperatorEvent e;
  ASSERT_TRUE(w.poll_event(e));
  EXPECT_EQ(e.kind, sim::OperatorEvent::Kind::kLit);
  EXPECT_EQ(e.command, 1);  // priority 1 before 2
  EXPECT_FALSE(w.poll_event(e));
  int lit = 0;
  for (int v = 0; v < w.valve_count(); ++v) lit += w.valve(v).lit;
  EXPECT_EQ(lit, 1);
  w.step(1.5);
  ASSERT_TRUE(w.poll_event(e));
  EXPECT_EQ(e.kind, sim::OperatorEvent::Kind::kTimedOut);
  EXPECT_EQ(e.command, 1);
  ASSERT_TRUE(w.poll_event(e));
  EXPECT_EQ(e.kind, sim::OperatorEvent::Kind::kLit);
  EXPECT_EQ(e.command, 0);
  EXPECT_TRUE(w.valve(1).lit);
  EXPECT_FALSE(w.valve(5).lit);
  w.step(4.0);  // command 0 times out at 2.5 s; command 2 falls due at 5 s
  ASSERT_TRUE(w.poll_event(e));
  EXPECT_EQ(e.kind, sim::OperatorEvent::Kind::kTimedOut);
  ASSERT_TRUE(w.poll_event(e));
  EXPECT_EQ(e.kind, sim::OperatorEvent::Kind::kLit);
  EXPECT_EQ(e.command, 2);
  EXPECT_NEAR(e.time_s, 5.0, 2e-3);
}

}  // namespace

TEST(Operator, RestartedScheduleLightsItsCommandsAgainCountedFromTheRestart) {
  // Nobody turns the wheel: each command times out, and only then may the schedule restart.
  sim::Scene scene = sim_test::single_valve(Eigen::Isometry3d::Identity());
  sim::OperatorCommand c;
  c.valve = 0;
  c.timeout_s = 0.5;
  c.at_s = 0.2;
  scene.schedule = {c, c};
  scene.schedule[1].at_s = 0.3;
  sim::World w(sim_test::robot(), scene, 1);
  EXPECT_FALSE(w.schedule_over());
  EXPECT_FALSE(w.restart_schedule());
  w.step(2.0);
  ASSERT_TRUE(w.schedule_over());
  // Unread events would be lost by a restart: refused until the runner has polled them.
  EXPECT_FALSE(w.restart_schedule());
  int events = 0;
  sim::OperatorEvent e;
  while (w.poll_event(e)) ++events;
  EXPECT_EQ(events, 4);  // lit and timed out, twice
  const double restarted_at = w.time();
  ASSERT_TRUE(w.restart_schedule());
  EXPECT_EQ(w.schedule_rounds(), 1);
  EXPECT_FALSE(w.schedule_over());
  for (const sim::CommandStatus& s : w.commands()) EXPECT_FALSE(s.lit || s.done || s.timed_out);
  w.step(0.1);
  EXPECT_FALSE(w.poll_event(e));  // at_s 0.2 counts from the restart, not from t = 0
  w.step(0.15);
  ASSERT_TRUE(w.poll_event(e));
  EXPECT_EQ(e.kind, sim::OperatorEvent::Kind::kLit);
  EXPECT_EQ(e.command, 0);
  EXPECT_NEAR(e.time_s - restarted_at, 0.2, 2e-3);
  EXPECT_TRUE(w.valve(0).lit);
}
