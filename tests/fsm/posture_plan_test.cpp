// Step 5's posture: found on another branch when the servo's own way runs into a limit, kept when
// it has room, refused when nothing reaches the pose or the line after it; and the legs by which
// a joint-space move gets to a posture (fsm::joint_legs).
#include "fsm/posture_plan.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "daemon/config/config.hpp"
#include "daemon/config/core_params.hpp"
#include "daemon/config/robot_loader.hpp"
#include "fsm/joint_legs.hpp"
#include "kinematics/control_law.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "ordered_draw.hpp"

namespace {

using kinematics::JointVector;
using kinematics::Pose;
using kinematics::ToolFrame;

struct Fixture : ::testing::Test {
  Fixture()
      : config(valved::load_config(std::string(VALVED_SOURCE_DIR) + "/etc/valved.yaml")),
        robot(valved::load_robot(config)),
        arm(robot.arm(kinematics::Side::kRight)),
        params(valved::to_core_params(config).control) {}

  /// Whether the plain servo gets from q to target within `seconds` (a perfect robot).
  bool servo_reaches(JointVector q, const Pose& target, double seconds) {
    for (double t = 0.0; t < seconds; t += params.period_s) {
      const auto s = kinematics::control_step(arm, data, params, q, target, ToolFrame::kGripper);
      if (s.position_error_m < 1e-3 && s.orientation_error_rad < 0.01) return true;
      q += kinematics::limit_joint_velocity(arm, params, q, s.qdot) * params.period_s;
    }
    return false;
  }

  /// The right arm where the servo stalled in a trial: w0 at 3.04 of 3.059.
  static JointVector stalled_wrist() {
    JointVector q;
    q << -0.801, 0.183, -1.329, 1.894, 3.042, 0.827, -1.984;
    return q;
  }
  /// A target a little further round for w0 from there: reachable with the wrist flipped.
  Pose beyond_the_wrist_stop() {
    JointVector beyond = stalled_wrist();
    beyond[4] = 3.0;
    beyond[3] = 1.75;
    Pose target = kinematics::forward(arm, data, beyond, ToolFrame::kGripper);
    target.translation() += target.linear().col(0) * 0.03;
    return target;
  }

  valved::Config config;
  kinematics::RobotDescription robot;
  kinematics::Arm arm;
  kinematics::ControllerParams params;
  kinematics::ArmData data;
};

}  // namespace

TEST_F(Fixture, WristAtItsLimitGetsThePostureOnTheOtherBranch) {
  // The right arm where the servo stalled in a trial (w0 at 3.04 of 3.059), and a target a
  // little further round for w0: the same pose is reachable with the wrist flipped.
  const JointVector stalled = stalled_wrist();
  const Pose target = beyond_the_wrist_stop();
  const bool servo = servo_reaches(stalled, target, 10.0);
  const fsm::PosturePlan plan =
      fsm::plan_posture(arm, data, params, target, nullptr, ToolFrame::kGripper, stalled, 0.05);
  ASSERT_TRUE(plan.found);
  const Pose at = kinematics::forward(arm, data, plan.q, ToolFrame::kGripper);
  EXPECT_LT((at.translation() - target.translation()).norm(), 2e-4);
  EXPECT_GE(plan.margin, 0.05);
  EXPECT_LT(std::abs(plan.q[4]), 3.059 - 0.1);
  EXPECT_FALSE(servo) << "the servo alone should stall here";
  EXPECT_TRUE(plan.joint_move);  // the servo's own way would not do
  for (int j = 0; j < 7; ++j) {
    EXPECT_GE(plan.q[j], arm.lower()[j]);
    EXPECT_LE(plan.q[j], arm.upper()[j]);
  }
}

TEST_F(Fixture, APostureWhoseJointPathPassesTheOtherArmIsNotGoneTo) {
  // The stalled wrist of the test above: its flip swings the hand round the forearm. With the
  // other arm standing where the hand passes, that posture is refused; clear of it, it is not.
  const JointVector stalled = stalled_wrist();
  const Pose target = beyond_the_wrist_stop();
  const fsm::PosturePlan free =
      fsm::plan_posture(arm, data, params, target, nullptr, ToolFrame::kGripper, stalled, 0.05);
  ASSERT_TRUE(free.found);
  ASSERT_TRUE(free.joint_move);
  // A post through the point the hand passes half way along the flip.
  const JointVector mid = 0.5 * (stalled + free.q);
  const Eigen::Vector3d hand = kinematics::centre_line(arm, data, mid)[3];
  const kinematics::CentreLine post = {hand - Eigen::Vector3d(0, 0, 0.3), hand - Eigen::Vector3d(0, 0, 0.1),
                                       hand + Eigen::Vector3d(0, 0, 0.1), hand + Eigen::Vector3d(0, 0, 0.3)};
  ASSERT_LT(kinematics::joint_path_clearance(arm, data, stalled, free.q, post, 0.1), 0.15);
  const fsm::PosturePlan blocked = fsm::plan_posture(arm, data, params, target, nullptr, ToolFrame::kGripper,
                                                     stalled, 0.05, 0.0, 0.0, false, &post, 0.15);
  if (blocked.found) {  // another posture, or none at all
    EXPECT_GE(kinematics::joint_path_clearance(arm, data, stalled, blocked.q, post, 0.1), 0.15);
    EXPECT_GT((blocked.q - free.q).cwiseAbs().maxCoeff(), 1e-6);
  }
  // Far away, the same post changes nothing.
  kinematics::CentreLine far = post;
  for (auto& p : far) p += Eigen::Vector3d(0.0, 0.0, 3.0);
  const fsm::PosturePlan clear = fsm::plan_posture(arm, data, params, target, nullptr, ToolFrame::kGripper,
                                                   stalled, 0.05, 0.0, 0.0, false, &far, 0.15);
  ASSERT_TRUE(clear.found);
  EXPECT_LT((clear.q - free.q).cwiseAbs().maxCoeff(), 1e-12);
}

TEST_F(Fixture, APostureBehindTheTargetNearerTheOtherArmGivesWayToTheTargetItself) {
  // The joint-space move ends behind the target and the servo comes in from there; for an arm
  // working across, behind is towards the other arm's shoulder. Where the way there passes that
  // arm and the way to the target does not, the move goes to the target itself.
  const JointVector stalled = stalled_wrist();
  const Pose target = beyond_the_wrist_stop();
  const fsm::PosturePlan free =
      fsm::plan_posture(arm, data, params, target, nullptr, ToolFrame::kGripper, stalled, 0.05, 0.0, 0.1);
  ASSERT_TRUE(free.found);
  ASSERT_TRUE(free.joint_move);
  ASSERT_TRUE(free.has_backoff);
  // A post beside the way to the posture behind, clear of the way to the target.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  const Eigen::Vector3d behind = kinematics::centre_line(arm, data, free.q_backoff)[3];
  kinematics::CentreLine post{};
  bool placed = false;
  for (int k = 0; k < 5000 && !placed; ++k) {
    const Eigen::Vector3d p = behind + valved_test::draw3(u, rng);
    post = {p, p + Eigen::Vector3d(0, 0, 0.01), p + Eigen::Vector3d(0, 0, 0.02),
            p + Eigen::Vector3d(0, 0, 0.03)};
    placed = kinematics::joint_path_clearance(arm, data, stalled, free.q, post, 0.1) > 0.17 &&
             kinematics::joint_path_clearance(arm, data, stalled, free.q_backoff, post, 0.1) < 0.13;
  }
  ASSERT_TRUE(placed);
  const fsm::PosturePlan plan = fsm::plan_posture(arm, data, params, target, nullptr, ToolFrame::kGripper,
                                                  stalled, 0.05, 0.0, 0.1, false, &post, 0.15);
  ASSERT_TRUE(plan.found);
  EXPECT_TRUE(plan.joint_move);
  EXPECT_LT((plan.q - free.q).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_FALSE(plan.has_backoff);
}

TEST_F(Fixture, RoomyCurrentPostureIsKept) {
  JointVector q;
  q << -0.3, -0.4, 0.2, 1.2, -0.3, 0.8, 0.4;  // mid-range everywhere
  Pose target = kinematics::forward(arm, data, q, ToolFrame::kGripper);
  target.translation() += Eigen::Vector3d(0.02, -0.01, 0.01);
  const fsm::PosturePlan plan =
      fsm::plan_posture(arm, data, params, target, nullptr, ToolFrame::kGripper, q, 0.05);
  ASSERT_TRUE(plan.found);
  EXPECT_FALSE(plan.joint_move);
  EXPECT_LT((plan.q - q).cwiseAbs().maxCoeff(), 0.2);
}

TEST_F(Fixture, AfterAStallThePostureFromTheCurrentOneIsGoneToInJointSpace) {
  // IK from the current posture converging says nothing of the servo's way there; once the servo
  // has stalled (joint_space), even that posture is gone to in joint space.
  JointVector q;
  q << -0.3, -0.4, 0.2, 1.2, -0.3, 0.8, 0.4;
  Pose target = kinematics::forward(arm, data, q, ToolFrame::kGripper);
  target.translation() += Eigen::Vector3d(0.02, -0.01, 0.01);
  const fsm::PosturePlan servo =
      fsm::plan_posture(arm, data, params, target, nullptr, ToolFrame::kGripper, q, 0.05);
  const fsm::PosturePlan joint =
      fsm::plan_posture(arm, data, params, target, nullptr, ToolFrame::kGripper, q, 0.05, 0.0, 0.1, true);
  ASSERT_TRUE(servo.found);
  ASSERT_TRUE(joint.found);
  EXPECT_FALSE(servo.joint_move);
  EXPECT_TRUE(joint.joint_move);
  EXPECT_LT((joint.q - servo.q).cwiseAbs().maxCoeff(), 1e-9);  // the same posture, another way there
  EXPECT_TRUE(joint.has_backoff);
  const Pose at = kinematics::forward(arm, data, joint.q, ToolFrame::kGripper);
  EXPECT_LT((at.translation() - target.translation()).norm(), 2e-4);
}

TEST_F(Fixture, NothingReachesAPoseTwoMetresAwayOrALineBeyondReach) {
  JointVector q;
  q << -0.3, -0.4, 0.2, 1.2, -0.3, 0.8, 0.4;
  Pose far = kinematics::forward(arm, data, q, ToolFrame::kGripper);
  far.translation() += Eigen::Vector3d(2.0, 0.0, 0.0);
  EXPECT_FALSE(fsm::plan_posture(arm, data, params, far, nullptr, ToolFrame::kGripper, q, 0.05).found);
  // A reachable start whose straight line would end 2 m further on.
  const Pose start = kinematics::forward(arm, data, q, ToolFrame::kGripper);
  Pose end = start;
  end.translation() += start.linear().col(2) * 2.0;
  EXPECT_TRUE(fsm::plan_posture(arm, data, params, start, nullptr, ToolFrame::kGripper, q, 0.05).found);
  EXPECT_FALSE(fsm::plan_posture(arm, data, params, start, &end, ToolFrame::kGripper, q, 0.05).found);
}

TEST_F(Fixture, AShortJointMoveIsOneStraightLeg) {
  const fsm::SwingPosture swing = valved::to_core_params(config).swing;
  JointVector from, to;
  from << 0.3, -0.5, 0.1, 1.4, 0.2, 0.9, -0.4;
  to << -0.4, -1.0, 0.6, 1.1, -0.5, 1.2, 1.5;  // wrist and elbow far, s0 within the swing
  ASSERT_LT(std::abs(to[0] - from[0]), swing.s0_rad);
  const fsm::JointLegs legs = fsm::joint_legs(from, to, swing);
  ASSERT_EQ(legs.count, 1);
  EXPECT_EQ(legs.q[0], to);
}

TEST_F(Fixture, AnArmSwungAcrossFromItsParkCrossesLiftedOverThePanelsNotThroughThem) {
  // The schedule's right/a (seed 3): the left arm from its park to its looking posture for the
  // right panel. Straight in joint space, or swung folded as parked, its palm brushed a wheel of
  // the left panel, 0.83 m out from the base (etc/scenes/paper.yaml).
  const fsm::SwingPosture swing = valved::to_core_params(config).swing;
  const kinematics::Arm left(robot.arm(kinematics::Side::kLeft));
  const JointVector park = config.procedure.park_q[0];
  JointVector across;
  across << -1.167, -0.779, -1.165, 1.119, -1.928, -1.163, 2.263;
  ASSERT_GT(std::abs(across[0] - park[0]), swing.s0_rad);
  const fsm::JointLegs legs = fsm::joint_legs(park, across, swing);
  ASSERT_EQ(legs.count, 3);
  // Lift: only the shoulder's lift and the elbow, never lowered or unbent.
  for (const int j : {0, 2, 4, 5, 6}) EXPECT_EQ(legs.q[0][j], park[j]) << "joint " << j;
  EXPECT_EQ(legs.q[0][1], std::min(park[1], swing.s1_rad));
  EXPECT_EQ(legs.q[0][3], std::max(park[3], swing.e1_rad));
  // Across: the goal's heading and wrist, the lift kept.
  for (const int j : {0, 4, 5, 6}) EXPECT_EQ(legs.q[1][j], across[j]) << "joint " << j;
  for (const int j : {1, 2, 3}) EXPECT_EQ(legs.q[1][j], legs.q[0][j]) << "joint " << j;
  EXPECT_EQ(legs.q[2], across);

  // The panels stand 0.9 m out at +-35 deg, their tops 0.4 m up, wheels 8 cm in front. The lowest
  // the gripper comes while it is out there (0.7 m from the base axis, within 1 rad of ahead).
  auto lowest_out_front = [&](const JointVector& a, const JointVector& b) {
    double z = 1e9;
    for (int k = 0; k <= 100; ++k) {
      const JointVector q = a + (b - a) * (k / 100.0);
      const Eigen::Vector3d p = kinematics::forward(left, data, q, ToolFrame::kGripper).translation();
      if (std::hypot(p.x(), p.y()) > 0.7 && std::abs(std::atan2(p.y(), p.x())) < 1.0) z = std::min(z, p.z());
    }
    return z;
  };
  EXPECT_LT(lowest_out_front(park, across), 0.3);  // straight: through the panels' height
  JointVector from = park;
  for (int i = 0; i < legs.count - 1; ++i) {  // lifted and swung: over them
    EXPECT_GT(lowest_out_front(from, legs.q[i]), 0.5) << "leg " << i;
    from = legs.q[i];
  }
}
