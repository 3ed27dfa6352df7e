// forward() and jacobian() reuse the joint frames an ArmData already holds for the same arm and
// joints: what they return must be what a fresh workspace computes, bit for bit, whatever the
// order of calls, arms and tool frames.

#include "kinematics/forward_kinematics.hpp"

#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "kinematics/jacobian.hpp"
#include "test_robot.hpp"

namespace {

using kinematics::JointVector;
using kinematics::Pose;
using kinematics::Side;
using kinematics::ToolFrame;
using kinematics_test::arm;

constexpr unsigned kSeed = 20150102;

Pose fresh_forward(const kinematics::Arm& a, const JointVector& q, ToolFrame frame) {
  kinematics::ArmData data;
  return kinematics::forward(a, data, q, frame);
}

kinematics::Jacobian fresh_jacobian(const kinematics::Arm& a, const JointVector& q, ToolFrame frame) {
  kinematics::ArmData data;
  return kinematics::jacobian(a, data, q, frame);
}

TEST(ForwardKinematics, ASharedWorkspaceGivesWhatAFreshOneGives) {
  std::mt19937_64 rng(kSeed);
  std::uniform_int_distribution<int> pick(0, 3);
  kinematics::ArmData shared;
  JointVector q[2] = {kinematics_test::random_joints(arm(Side::kLeft), rng),
                      kinematics_test::random_joints(arm(Side::kRight), rng)};
  for (int k = 0; k < 2000; ++k) {
    SCOPED_TRACE("seed " + std::to_string(kSeed) + ", call " + std::to_string(k));
    const int s = pick(rng) % 2;
    const kinematics::Arm& a = arm(s == 0 ? Side::kLeft : Side::kRight);
    // Mostly the same joints again (the reuse), sometimes a new posture or a one-ulp change.
    const int change = pick(rng);
    if (change == 0) q[s] = kinematics_test::random_joints(a, rng);
    if (change == 1)
      q[s][k % kinematics::kArmJoints] = std::nextafter(q[s][k % kinematics::kArmJoints], 10.0);
    const auto frame = static_cast<ToolFrame>(pick(rng));
    if (k % 3 == 0) {
      const kinematics::Jacobian& j = kinematics::jacobian(a, shared, q[s], frame);
      ASSERT_TRUE(j == fresh_jacobian(a, q[s], frame));
    } else {
      const Pose& p = kinematics::forward(a, shared, q[s], frame);
      ASSERT_TRUE(p.matrix() == fresh_forward(a, q[s], frame).matrix());
    }
  }
}

TEST(ForwardKinematics, AnotherModelOfTheSameArmIsNotMistakenForIt) {
  // Two models built from different descriptions: the workspace must not reuse one's frames for
  // the other, even at the same joints.
  kinematics::ArmDescription shifted = kinematics_test::robot().arm(Side::kLeft);
  shifted.joints[3].origin.xyz.x() += 0.05;
  const kinematics::Arm a(kinematics_test::robot().arm(Side::kLeft));
  const kinematics::Arm b(shifted);
  EXPECT_NE(a.id(), b.id());
  kinematics::ArmData data;
  const JointVector q = a.middle();
  const Eigen::Vector3d pa = kinematics::forward(a, data, q).translation();
  const Eigen::Vector3d pb = kinematics::forward(b, data, q).translation();
  EXPECT_TRUE(pa == fresh_forward(a, q, ToolFrame::kGripper).translation());
  EXPECT_TRUE(pb == fresh_forward(b, q, ToolFrame::kGripper).translation());
  EXPECT_GT((pa - pb).norm(), 1e-3);
}

}  // namespace
