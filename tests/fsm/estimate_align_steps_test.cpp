// Steps 4 and 5 (fsm/src/steps/estimate_align_steps.cpp): the estimate, the alignment and the
// measurements at the standoff.
#include <algorithm>
#include <cmath>
#include <vector>

#include "machine_driver.hpp"

using namespace machine_test;

TEST(Machine, AtTheStandoffALastJointWithoutRoomForTheTurnTakesAnotherGripByThatJointAlone) {
  // The plan judged the room on its IK posture; the servo may hold the pose with the last joint
  // elsewhere. Here it stands 0.5 rad from its upper stop and the clockwise turn needs ~1.9 rad.
  Driver d;
  ASSERT_TRUE(d.to_standoff());
  const Eigen::Matrix3d first = d.out.arm.target.linear();
  d.in.arms[0].gripper.linear() = first;
  d.in.arms[0].q[6] = d.m.params().wrist_upper_rad[0] - 0.5;
  for (int i = 0; i < 500 && d.m.state() == State::kAlignment && d.out.arm.mode != ArmMode::kTurn; ++i)
    d.tick();
  ASSERT_EQ(d.m.state(), State::kAlignment);
  ASSERT_EQ(d.out.arm.mode, ArmMode::kTurn);
  // Whole spoke gaps, away from the upper stop, far enough that the turn then fits.
  const fsm::MachineParams& p = d.m.params();
  const double step = 2.0 * M_PI / p.spoke_count;
  const double roll = d.out.arm.turn_rad;
  EXPECT_NEAR(std::remainder(roll, step), 0.0, 1e-6);
  const double q_at = d.in.arms[0].q[6] + p.wrist_axis_sign[0] * roll;
  EXPECT_LE(q_at + p.wrist_axis_sign[0] * (1.57 + p.turn_play_rad + p.max_turn_extra_rad),
            p.wrist_upper_rad[0]);
  EXPECT_GE(q_at, p.wrist_lower_rad[0]);
  d.in.arms[0].q[6] = q_at;
  ASSERT_TRUE(d.until(State::kApproach, 500));
  const Eigen::Matrix3d next = d.out.arm.target.linear();
  EXPECT_LT((next.col(2) - first.col(2)).norm(), 1e-9);  // the same axis into the wheel
  // The new grip is the old one rolled by the joint's turn about that axis.
  const Eigen::Matrix3d rolled = Eigen::AngleAxisd(roll, first.col(2)).toRotationMatrix() * first;
  EXPECT_LT((next - rolled).norm(), 1e-6);
}

TEST(Machine, AtTheStandoffALastJointWithRoomKeepsItsGrip) {
  Driver d;
  ASSERT_TRUE(d.to_standoff());
  const Eigen::Matrix3d first = d.out.arm.target.linear();
  d.in.arms[0].gripper.linear() = first;
  d.in.arms[0].q[6] = 0.0;
  bool turned = false;
  for (int i = 0; i < 500 && d.m.state() == State::kAlignment; ++i) {
    d.tick();
    turned = turned || d.out.arm.mode == ArmMode::kTurn;
  }
  EXPECT_FALSE(turned);
  ASSERT_EQ(d.m.state(), State::kApproach);
  EXPECT_LT((d.out.arm.target.linear() - first).norm(), 1e-9);
}

namespace {

/// Runs a job to the standoff, where the hand then sees the normal `seen` (and its mirror
/// `mirror`), and returns the line's end pose.
kinematics::Pose line_end_after_standoff_sees(const Eigen::Vector3d& seen, const Eigen::Vector3d& mirror) {
  Driver d;
  EXPECT_TRUE(d.to_standoff());
  d.in.hands[0].n_base = seen;
  d.in.hands[0].n_mirror_base = mirror;
  EXPECT_TRUE(d.until(State::kApproach, 500));
  EXPECT_EQ(d.out.arm.mode, ArmMode::kLine);
  return d.out.arm.target;
}

Eigen::Vector3d about_z(double deg) {
  return Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(-1, 0, 0);
}

}  // namespace

TEST(Machine, AtTheStandoffTheNormalSeenThereSetsTheLine) {
  // Step 4 saw the normal (-1, 0, 0); the closer look at the standoff sees it 4 deg off.
  const Eigen::Vector3d n = about_z(4.0);
  const kinematics::Pose end = line_end_after_standoff_sees(n, about_z(-25.0));
  const fsm::MachineParams p = Driver::params();
  const Eigen::Vector3d valve(0.8, 0.3, 0.1);
  EXPECT_LT((end.linear().col(2) + n).norm(), 1e-6);  // the gripper axis into the wheel
  EXPECT_LT((end.translation() - (valve - (p.insertion_depth_m - p.approach_margin_m) * n)).norm(), 1e-6);
}

TEST(Machine, AtTheStandoffANormalFarFromStepFoursIsNotAveragedIn) {
  // 12 deg off: beyond the gate, the planar ambiguity's other branch rather than a better look.
  const kinematics::Pose end = line_end_after_standoff_sees(about_z(12.0), about_z(-30.0));
  EXPECT_LT((end.linear().col(2) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-6);
}

TEST(Machine, ValveSwitchedOffOnTheWayInAbortsAndReturns) {
  Driver d;
  d.reach_after = 100;  // a slow alignment
  d.run_to(State::kAlignment);
  d.tick(5);
  d.hand_sees_nothing(Side::kLeft);
  const double t0 = d.in.t;
  // On the way (a joint-space move may turn the camera away) the dark view is not judged ...
  d.tick(80);
  EXPECT_EQ(d.m.state(), State::kAlignment);
  // ... at the standoff, facing the wheel, it is.
  ASSERT_TRUE(d.until(State::kAborting, 100));
  EXPECT_EQ(d.last_transition.reason, Reason::kValveSwitchedOff);
  EXPECT_GE(d.in.t - t0, 95 * 0.02);
  d.tick();
  EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kCamera);  // back to the looking pose
  d.reach_after = 3;
  ASSERT_TRUE(d.until(State::kIdle));
  EXPECT_FALSE(d.last_result.success);
  EXPECT_EQ(d.last_result.reason, Reason::kValveSwitchedOff);
}

TEST(Machine, LedsLostWhileEstimatingAreBackToHeadSearchByTheirOwnReason) {
  Driver d;
  d.run_to(State::kPoseEstimation);
  d.hand_sees_nothing(Side::kLeft);
  const double t0 = d.in.t;
  ASSERT_TRUE(d.until(State::kHeadSearch, 500));
  EXPECT_EQ(d.last_transition.from, State::kPoseEstimation);
  EXPECT_EQ(d.last_transition.reason, Reason::kLedsLostInEstimation);
  EXPECT_GE(d.in.t - t0, d.m.params().occlusion_timeout_s);
  EXPECT_TRUE(d.m.has_job());  // the job is still wanted
}
