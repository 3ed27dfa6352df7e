// How close two arms come: segment distance against brute force, the centre line through the
// joints forward kinematics puts there, and a joint-space path's clearance, which sees the other
// arm in the middle of a path whose two ends are clear of it, and the way out of a tight spot.
#include "kinematics/arm_clearance.hpp"

#include <random>

#include <gtest/gtest.h>

#include "kinematics/forward_kinematics.hpp"
#include "ordered_draw.hpp"
#include "test_robot.hpp"

namespace {

using kinematics::JointVector;
using kinematics::Side;

double sampled_distance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                        const Eigen::Vector3d& q2) {
  double least = 1e9;
  for (int i = 0; i <= 300; ++i)
    for (int j = 0; j <= 300; ++j)
      least = std::min(least, ((p1 + (q1 - p1) * (i / 300.0)) - (p2 + (q2 - p2) * (j / 300.0))).norm());
  return least;
}

/// The left arm's s0 swinging from pointing out left (`from`) to pointing ahead (`to`), and a post
/// standing where the hand passes half way, at s0 = 0.2.
struct SwingPastAPost {
  JointVector from, to;
  kinematics::CentreLine post;
};

SwingPastAPost swing_past_a_post(const kinematics::Arm& arm, kinematics::ArmData& data) {
  SwingPastAPost s;
  s.from << 1.2, -0.3, 0.0, 0.8, 0.0, 0.8, 0.0;
  s.to = s.from;
  s.to[0] = -0.8;
  JointVector mid = s.from;
  mid[0] = 0.2;
  const Eigen::Vector3d hand = kinematics::centre_line(arm, data, mid)[3];
  s.post = {hand - Eigen::Vector3d(0, 0, 0.3), hand - Eigen::Vector3d(0, 0, 0.2),
            hand + Eigen::Vector3d(0, 0, 0.2), hand + Eigen::Vector3d(0, 0, 0.3)};
  return s;
}

}  // namespace

TEST(ArmClearance, SegmentDistanceIsTheLeastOverBothSegments) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto point = [&] { return valved_test::draw3(u, rng); };
  for (int k = 0; k < 60; ++k) {
    const Eigen::Vector3d p1 = point(), q1 = point(), p2 = point();
    // Every fifth pair parallel, every seventh with a point-like segment: the degenerate branches.
    const Eigen::Vector3d q2 = k % 5 == 0 ? (p2 + (q1 - p1) * 0.7).eval() : k % 7 == 0 ? p2 : point();
    const double exact = kinematics::segment_distance(p1, q1, p2, q2);
    const double sampled = sampled_distance(p1, q1, p2, q2);
    EXPECT_LE(exact, sampled + 1e-12) << k;
    EXPECT_GT(exact, sampled - 0.01) << k;  // samples every ~7 mm along segments under 2 m
  }
}

TEST(ArmClearance, TheCentreLineRunsThroughShoulderElbowWristAndTheGripperEndpoint) {
  const kinematics::Arm& arm = kinematics_test::arm(Side::kLeft);
  kinematics::ArmData data;
  std::mt19937_64 rng(8);
  const JointVector q = kinematics_test::random_joints(arm, rng);
  const kinematics::CentreLine line = kinematics::centre_line(arm, data, q);
  kinematics::ArmData fresh;
  const Eigen::Vector3d tip =
      kinematics::forward(arm, fresh, q, kinematics::ToolFrame::kGripper).translation();
  EXPECT_LT((line[0] - fresh.joint_position[1]).norm(), 1e-12);  // s1
  EXPECT_LT((line[1] - fresh.joint_position[3]).norm(), 1e-12);  // e1
  EXPECT_LT((line[2] - fresh.joint_position[5]).norm(), 1e-12);  // w1
  EXPECT_LT((line[3] - tip).norm(), 1e-12);
  // The upper arm, forearm and hand are as long in every posture.
  const JointVector q2 = kinematics_test::random_joints(arm, rng);
  const kinematics::CentreLine other = kinematics::centre_line(arm, data, q2);
  for (int s = 0; s < 3; ++s)
    EXPECT_NEAR((line[s + 1] - line[s]).norm(), (other[s + 1] - other[s]).norm(), 1e-9);
}

TEST(ArmClearance, AJointPathSeesTheOtherArmBetweenItsClearEnds) {
  // The left arm's s0 swings from pointing out left to pointing ahead; a post stands where the
  // hand passes half way. Both ends are clear of it, the path is not.
  const kinematics::Arm& arm = kinematics_test::arm(Side::kLeft);
  kinematics::ArmData data;
  const auto [from, to, post] = swing_past_a_post(arm, data);
  const double at_from = kinematics::centre_line_distance(kinematics::centre_line(arm, data, from), post);
  const double at_to = kinematics::centre_line_distance(kinematics::centre_line(arm, data, to), post);
  ASSERT_GT(at_from, 0.2);
  ASSERT_GT(at_to, 0.2);
  const double along = kinematics::joint_path_clearance(arm, data, from, to, post, 0.05);
  EXPECT_LT(along, 0.03);
  // Sampled densely the same path finds no less: the sampling step is fine enough.
  EXPECT_GT(along, kinematics::joint_path_clearance(arm, data, from, to, post, 0.005) - 0.02);
}

TEST(ArmClearance, APathKeepsClearWhenItStaysOutOrNeverComesNearerThanItStarts) {
  // The same swing and post: from beside the post straight away from it is the way out; from
  // either side through it is not; a path that stays on the far side keeps clear.
  const kinematics::Arm& arm = kinematics_test::arm(Side::kLeft);
  kinematics::ArmData data;
  const auto [from, to, post] = swing_past_a_post(arm, data);
  JointVector near_mid = from;
  near_mid[0] = 0.1;
  const double keep_out = 0.15;
  ASSERT_LT(kinematics::centre_line_distance(kinematics::centre_line(arm, data, near_mid), post), keep_out);
  EXPECT_TRUE(kinematics::joint_path_keeps_clear(arm, data, near_mid, to, post, keep_out, 0.01));
  EXPECT_FALSE(kinematics::joint_path_keeps_clear(arm, data, near_mid, from, post, keep_out, 0.01));
  EXPECT_FALSE(kinematics::joint_path_keeps_clear(arm, data, from, to, post, keep_out, 0.01));
  JointVector far = to;
  far[0] = -0.5;
  ASSERT_GT(kinematics::joint_path_clearance(arm, data, far, to, post, 0.01), keep_out);
  EXPECT_TRUE(kinematics::joint_path_keeps_clear(arm, data, far, to, post, keep_out, 0.01));
}
