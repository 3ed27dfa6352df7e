// kinematics::joint_path_keeps_in_front: a swing whose ends stand in front of a wall but whose
// middle passes the hand through it is refused; one that stays in front is not; one starting
// nearer than the keep-out passes while it never comes nearer than it starts.
#include "kinematics/plane_clearance.hpp"

#include <gtest/gtest.h>

#include "kinematics/arm_clearance.hpp"
#include "test_robot.hpp"

namespace {

using kinematics::JointVector;
using kinematics::Side;

}  // namespace

TEST(PlaneClearance, TheHandsDistanceIsItsNearerEndsToThePlane) {
  const kinematics::Arm& arm = kinematics_test::arm(Side::kLeft);
  kinematics::ArmData data;
  JointVector q;
  q << 0.4, -0.3, 0.0, 1.2, 0.0, 0.6, 0.0;
  const kinematics::CentreLine line = kinematics::centre_line(arm, data, q);
  const Eigen::Vector3d n = -Eigen::Vector3d::UnitX();
  const Eigen::Vector3d point(1.0, 0.0, 0.0);
  const double expected = std::min((line[2] - point).dot(n), (line[3] - point).dot(n));
  EXPECT_NEAR(kinematics::hand_plane_distance(arm, data, q, point, n), expected, 1e-12);
}

TEST(PlaneClearance, ASwingThroughTheWallBetweenClearEndsIsRefused) {
  const kinematics::Arm& arm = kinematics_test::arm(Side::kLeft);
  kinematics::ArmData data;
  // s0 swinging the hand from out left, past straight ahead (the arm is mounted turned 45 deg
  // out: s0 = -pi/4), to the right: half way it reaches farthest along +x.
  JointVector from, to, mid;
  from << 0.8, -0.3, 0.0, 0.8, 0.0, 0.8, 0.0;
  to = from;
  to[0] = -1.6;
  mid = from;
  mid[0] = -M_PI / 4;
  const Eigen::Vector3d n = -Eigen::Vector3d::UnitX();  // the wall faces the robot
  const double ends = std::min(kinematics::hand_plane_distance(arm, data, from, Eigen::Vector3d::Zero(), n),
                               kinematics::hand_plane_distance(arm, data, to, Eigen::Vector3d::Zero(), n));
  const double middle = kinematics::hand_plane_distance(arm, data, mid, Eigen::Vector3d::Zero(), n);
  ASSERT_GT(ends, middle + 0.2) << "the set-up: the middle of the swing reaches farthest out";
  // A wall 5 cm beyond where the middle of the swing reaches: in front all along.
  const Eigen::Vector3d clear_wall(-middle + 0.05, 0.0, 0.0);
  EXPECT_TRUE(kinematics::joint_path_keeps_in_front(arm, data, from, to, clear_wall, n, 0.04));
  // One the middle passes 5 cm behind, its ends 15 cm or more in front: refused.
  const Eigen::Vector3d wall(-middle - 0.05, 0.0, 0.0);
  ASSERT_GT(kinematics::hand_plane_distance(arm, data, from, wall, n), 0.15);
  ASSERT_GT(kinematics::hand_plane_distance(arm, data, to, wall, n), 0.15);
  EXPECT_FALSE(kinematics::joint_path_keeps_in_front(arm, data, from, to, wall, n, 0.04));
}

TEST(PlaneClearance, FromNearerThanTheKeepOutAWayThatNeverComesNearerIsAllowed) {
  const kinematics::Arm& arm = kinematics_test::arm(Side::kLeft);
  kinematics::ArmData data;
  JointVector mid, out;
  mid << -M_PI / 4, -0.3, 0.0, 0.8, 0.0, 0.8, 0.0;  // pointing straight ahead
  out = mid;
  out[0] = 0.8;  // swung out to the side: away from a wall ahead
  const Eigen::Vector3d n = -Eigen::Vector3d::UnitX();
  const double at_mid = kinematics::hand_plane_distance(arm, data, mid, Eigen::Vector3d::Zero(), n);
  const Eigen::Vector3d wall(-at_mid - 0.02, 0.0, 0.0);  // the hand starts 2 cm in front of it
  EXPECT_TRUE(kinematics::joint_path_keeps_in_front(arm, data, mid, out, wall, n, 0.08));
  // ... but not the way in from out there, which ends nearer than the keep-out.
  EXPECT_FALSE(kinematics::joint_path_keeps_in_front(arm, data, out, mid, wall, n, 0.08));
}
