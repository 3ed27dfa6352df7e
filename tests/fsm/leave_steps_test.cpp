// Step 6d and after (fsm/src/steps/leave_steps.cpp): the way back, T_wait, parking the other arm
// and aborting.
#include <algorithm>
#include <cmath>
#include <vector>

#include "machine_driver.hpp"

using namespace machine_test;

TEST(Machine, AReturnWhoseLookingPoseIsOutOfReachEndsTheTurnedJobWhereTheArmStands) {
  // Step 2 may find the LEDs before its looking pose: the pose may never be reachable.
  Driver d;
  d.run_to(State::kTurn);
  ASSERT_TRUE(d.until(State::kReturn));
  for (int i = 0;
       i < 200 && !(d.out.arm.mode == ArmMode::kPose && d.out.arm.frame == kinematics::ToolFrame::kCamera);
       ++i) {
    d.tick();
  }
  ASSERT_EQ(d.out.arm.mode, ArmMode::kPose);
  EXPECT_TRUE(d.out.arm.plan);  // found by IK, not left to the servo's own way
  d.unreachable = true;
  ASSERT_TRUE(d.until(State::kWait, 50));
  EXPECT_TRUE(d.last_result.happened);
  EXPECT_TRUE(d.last_result.success);
}

TEST(Machine, AReturnNearTheOtherArmBacksOutNoFurtherAndRetracesStep5ByTheServo) {
  // An arm working across: backing out along the wheel's axis brings its wrist towards the other
  // arm's shoulder, and the joint-space way back passes it. The back-off ends where it closes on that arm;
  // the servo retraces step 5's way.
  Driver d;
  ASSERT_TRUE(d.right_arm_sees());
  kinematics::Pose aligned_from = kinematics::Pose::Identity();
  aligned_from.translation() = Eigen::Vector3d(0.5, -0.2, 0.3);
  aligned_from.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()).toRotationMatrix();
  d.in.arms[1].gripper = aligned_from;  // where the gripper is when step 5 begins
  ASSERT_TRUE(d.until(State::kAlignment));
  d.in.arms[1].gripper = kinematics::Pose::Identity();
  ASSERT_LT(0.2, d.m.params().arm_near_m);
  d.in.arms_apart_m = 0.2;
  ASSERT_TRUE(d.until(State::kReturn));
  ASSERT_EQ(d.out.arm.mode, ArmMode::kLine);
  d.reach_after = 1000000;  // the back-off would go on
  d.tick(5);
  ASSERT_EQ(d.out.arm.mode, ArmMode::kLine);
  d.in.arms_apart_m = 0.197;  // within the reading's noise
  d.tick(5);
  ASSERT_EQ(d.out.arm.mode, ArmMode::kLine);
  d.in.arms_apart_m = 0.19;  // closing
  d.tick();
  EXPECT_EQ(d.out.arm.mode, ArmMode::kJoint);
  d.unreachable = true;  // refused: its path passes the other arm
  d.reach_after = 1;
  for (int i = 0; i < 10 && d.out.arm.mode == ArmMode::kJoint; ++i) d.tick();
  ASSERT_EQ(d.out.arm.mode, ArmMode::kPose);
  EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kGripper);
  EXPECT_FALSE(d.out.arm.plan);
  EXPECT_TRUE(d.out.arm.target.isApprox(aligned_from));
  d.unreachable = false;
  for (int i = 0; i < 10 && d.out.arm.frame == kinematics::ToolFrame::kGripper; ++i) d.tick();
  EXPECT_EQ(d.out.arm.mode, ArmMode::kLine);  // out along the view axis, as step 3 came in
  EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kCamera);
  for (int i = 0; i < 10 && d.out.arm.mode == ArmMode::kLine; ++i) d.tick();
  EXPECT_EQ(d.out.arm.mode, ArmMode::kPose);
  EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kCamera);
  EXPECT_TRUE(d.out.arm.plan);
  ASSERT_TRUE(d.until(State::kWait));
  EXPECT_TRUE(d.last_result.success);
}

TEST(Machine, TheWayBackRetracesAPlannedAlignmentsJointPartToWhereItBegan) {
  // Step 5's planned move backs out first and then goes in joint space from there: the return
  // goes back in joint space to that posture, not on a straight joint path to the zoom posture,
  // which can sweep a neighbouring wheel.
  Driver d;
  ASSERT_TRUE(d.right_arm_sees());
  d.in.arms[1].q.setConstant(0.1);  // the zoom posture
  ASSERT_TRUE(d.until(State::kAlignment));
  kinematics::JointVector joint_from = kinematics::JointVector::Constant(0.3);
  d.in.motion.joint_started = true;  // the core: the joint part began here, after its retreat
  d.in.motion.joint_from = joint_from;
  d.tick(2);
  d.in.motion.joint_started = false;
  d.in.arms[1].q.setZero();
  d.in.arms_apart_m = d.m.params().arm_near_m + 0.1;
  ASSERT_TRUE(d.until(State::kReturn));
  for (int i = 0; i < 200 && d.out.arm.mode == ArmMode::kLine; ++i) d.tick();
  ASSERT_EQ(d.out.arm.mode, ArmMode::kJoint);
  EXPECT_EQ(d.out.arm.joint_target, joint_from);
}

TEST(Machine, AnArmSwappedInGoesToItsLookingPoseInJointSpace) {
  // The arm swapped in stands where its last job left it, often at a looking pose on its own
  // side: its servo's way across passed the wrist's singularity and stalled against s1 and e0.
  Driver d;
  ASSERT_TRUE(d.zoom_until_reach_asked());
  d.in.reach = {true, Side::kLeft, false};
  d.tick();
  d.in.reach = {true, Side::kRight, true};
  d.hand_sees_nothing(Side::kRight);
  d.tick();
  d.in.reach = {};
  d.reach_after = 3;
  ASSERT_TRUE(d.until(State::kArmSearch, 500));
  ASSERT_EQ(d.m.active_arm(), Side::kRight);
  d.tick(2);
  EXPECT_EQ(d.out.arm.side, Side::kRight);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kPose);
  EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kCamera);
  EXPECT_TRUE(d.out.arm.plan);
  EXPECT_TRUE(d.out.arm.joint_space);
  // From the looking pose the zoom is the servo's again: a short move the camera watches.
  d.reach_after = 3;
  d.hand_sees(Side::kRight);
  ASSERT_TRUE(d.until(State::kZoom, 200));
  d.tick();
  EXPECT_FALSE(d.out.arm.joint_space);
}

namespace {

/// Step 3 of a job on the left, with the reach check answering: only the right arm can.
void swap_to_the_right_arm(Driver& d) {
  ASSERT_TRUE(d.zoom_until_reach_asked());
  d.in.reach = {true, Side::kLeft, false};
  d.tick();
  d.in.reach = {true, Side::kRight, true};
  d.tick();
  d.in.reach = {};
}

}  // namespace

TEST(Machine, BeforeAnArmWorksAcrossTheOtherBacksOutFoldsAndSwingsToItsParkPosture) {
  // The idle arm would stand in front of the panel the other reaches across to: the arms met
  // whenever it was not parked first.
  const fsm::MachineParams p = Driver::params();
  Driver d(p);
  d.in.arms[0].gripper.translation() << 0.5, 0.4, 0.3;  // its axis along base z
  d.in.arms[0].q << 0.3, -0.2, 0.5, 1.0, -0.4, 0.9, 0.1;
  swap_to_the_right_arm(d);
  ASSERT_EQ(d.m.state(), State::kPark);
  EXPECT_EQ(d.m.active_arm(), Side::kLeft);
  // Near the wheel: first straight back along its own axis,
  EXPECT_EQ(d.out.arm.side, Side::kLeft);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kLine);
  EXPECT_LT((d.out.arm.target.translation() - Eigen::Vector3d(0.5, 0.4, 0.3 - p.park_backoff_m)).norm(),
            1e-12);
  // as far as it goes: a limit that stops it (s1, from the zoom pose) ends it within a second.
  EXPECT_GT(d.out.arm.stall_s, 0.0);
  EXPECT_LE(d.out.arm.stall_s, 1.0);
  d.reach_after = 3;
  for (int i = 0; i < 50 && d.out.arm.mode == ArmMode::kLine; ++i) d.tick();
  // then folded where it stands, shoulder and elbow as parked (the hand comes back to the robot),
  ASSERT_EQ(d.out.arm.mode, ArmMode::kJoint);
  EXPECT_EQ(d.out.arm.stall_s, 0.0);
  EXPECT_EQ(d.out.arm.side, Side::kLeft);
  kinematics::JointVector folded = d.in.arms[0].q;
  folded[1] = p.park_q[0][1];
  folded[3] = p.park_q[0][3];
  EXPECT_TRUE(d.out.arm.joint_target.isApprox(folded));
  // then joint space to the park posture itself.
  const std::uint32_t fold = d.out.arm.id;
  for (int i = 0; i < 50 && d.out.arm.id == fold; ++i) d.tick();
  EXPECT_EQ(d.m.state(), State::kPark);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kJoint);
  EXPECT_EQ(d.out.arm.side, Side::kLeft);
  EXPECT_TRUE(d.out.arm.joint_target.isApprox(p.park_q[0]));
  // Only then does the other arm move, in joint space, across to its looking pose.
  for (int i = 0; i < 50 && d.m.state() == State::kPark; ++i) {
    d.tick();
    if (d.m.state() == State::kPark) {
      EXPECT_EQ(d.out.arm.side, Side::kLeft);
    }
  }
  ASSERT_EQ(d.m.state(), State::kArmSearch);
  EXPECT_EQ(d.last_transition.reason, Reason::kArmParked);
  EXPECT_EQ(d.out.arm.side, Side::kRight);
  EXPECT_TRUE(d.out.arm.joint_space);
}

TEST(Machine, AParkedArmRetracesStep5OnlyIfItLeftThePostureStep5BeganFrom) {
  // Step 5 found no posture for any grip: the arm never left the posture it began
  // from. Parked, it backs out; going back to that posture then took the fingers onto the panel,
  // so it folds from there. An arm that did move retraces its way back first.
  for (const bool moved : {false, true}) {
    const fsm::MachineParams p = Driver::params();
    Driver d(p);
    const kinematics::JointVector began =
        (kinematics::JointVector() << 0.4, -0.3, 0.2, 1.1, -0.2, 0.8, 0.3).finished();
    d.in.arms[0].q = began;
    d.run_to(State::kAlignment);
    if (moved) d.in.arms[0].q[0] += 0.3;
    d.unreachable = true;  // no grip reaches the standoff: the other arm is asked, and can
    ASSERT_TRUE(d.until(State::kPark, 500)) << moved;
    ASSERT_EQ(d.out.arm.side, Side::kLeft);
    ASSERT_EQ(d.out.arm.mode, ArmMode::kLine) << moved;  // backing out, then
    d.unreachable = false;
    for (int i = 0; i < 50 && d.out.arm.mode == ArmMode::kLine; ++i) d.tick();
    ASSERT_EQ(d.out.arm.mode, ArmMode::kJoint) << moved;
    if (moved) {
      EXPECT_TRUE(d.out.arm.joint_target.isApprox(began));
    } else {
      EXPECT_DOUBLE_EQ(d.out.arm.joint_target[1], p.park_q[0][1]);  // the fold
      EXPECT_DOUBLE_EQ(d.out.arm.joint_target[3], p.park_q[0][3]);
    }
  }
}

TEST(Machine, AnArmThatCannotBeParkedFailsTheJobAndTheOtherNeverMoves) {
  Driver d;
  swap_to_the_right_arm(d);
  ASSERT_EQ(d.m.state(), State::kPark);
  d.reach_after = 3;
  d.unreachable = true;  // every phase stalls: the last leaves the arm short of its park posture
  for (int i = 0; i < 100 && d.m.state() == State::kPark; ++i) {
    d.tick();
    EXPECT_EQ(d.out.arm.side, Side::kLeft);
  }
  EXPECT_EQ(d.m.state(), State::kIdle);
  ASSERT_TRUE(d.last_result.happened);
  EXPECT_FALSE(d.last_result.success);
  EXPECT_EQ(d.last_result.reason, Reason::kParkUnreachable);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kHold);
}

TEST(Machine, AnArmThatWorkedAcrossIsParkedBeforeTheOtherWorksOnItsOwnSide) {
  Driver d;
  swap_to_the_right_arm(d);
  d.reach_after = 3;
  ASSERT_TRUE(d.until(State::kArmSearch, 500));
  d.hand_sees(Side::kRight);
  ASSERT_TRUE(d.until(State::kIdle, 20000));  // the right arm turned the left panel's valve
  ASSERT_TRUE(d.last_result.success);
  // Next valve on the left: the right arm still stands at that panel's looking pose.
  d.target(1, 3);
  ASSERT_TRUE(d.until(State::kHeadSearch));
  d.head_sees(1, true, 0.4);
  d.tick();
  ASSERT_EQ(d.m.state(), State::kPark);
  EXPECT_EQ(d.out.arm.side, Side::kRight);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kJoint);  // at a looking pose: no backing out, folded first
  ASSERT_TRUE(d.until(State::kArmSearch, 500));
  EXPECT_EQ(d.m.active_arm(), Side::kLeft);
  EXPECT_EQ(d.out.arm.side, Side::kLeft);
  ASSERT_TRUE(d.until(State::kIdle, 20000));
  // A valve on the right: each arm on its own side, nothing is in the way and nothing parks.
  d.target(2, 1);
  ASSERT_TRUE(d.until(State::kHeadSearch));
  d.head_sees(1, true, -0.4);
  d.hand_sees(Side::kRight);
  d.tick();
  EXPECT_EQ(d.m.state(), State::kArmSearch);
  EXPECT_EQ(d.m.active_arm(), Side::kRight);
}

TEST(Machine, ValveLitOnTheSamePanelDuringWaitGoesStraightToArmSearch) {
  Driver d;
  d.run_to(State::kWait);
  d.hand_sees_nothing(Side::kLeft);
  d.tick(5);
  d.target(1, 3);
  d.tick(5);
  EXPECT_EQ(d.m.state(), State::kWait);
  d.hand_sees(Side::kLeft);
  ASSERT_TRUE(d.until(State::kArmSearch, 5));
  EXPECT_EQ(d.last_transition.reason, Reason::kValveOnSamePanel);
  EXPECT_EQ(d.m.job().valve.valve, 3);
}

TEST(Machine, AfterTWaitAPendingJobStartsAHeadSearch) {
  Driver d;
  d.run_to(State::kWait);
  d.hand_sees_nothing(Side::kLeft);
  d.target(2, 1);
  d.tick();
  ASSERT_TRUE(d.until(State::kHeadSearch));
  EXPECT_EQ(d.last_transition.reason, Reason::kNewJob);
}

TEST(Machine, AbortInsideTheWheelLeavesAlongTheLine) {
  Driver d;
  d.reach_after = 3;
  d.run_to(State::kTurn);
  d.reach_after = 100;
  d.tick(2);
  d.command(CommandKind::kAbort);
  d.tick();
  EXPECT_TRUE(d.last_ack.accepted);
  EXPECT_EQ(d.m.state(), State::kAborting);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kLine);
  d.reach_after = 3;
  ASSERT_TRUE(d.until(State::kIdle));
  EXPECT_EQ(d.last_result.reason, Reason::kAbortCommand);
}
