// FK and the Jacobian against KDL, built from the same description, and the Jacobian against
// finite differences of our own FK.

#include <random>

#include <gtest/gtest.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "kdl_chain.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/jacobian.hpp"
#include "test_robot.hpp"

namespace {

using kinematics::JointVector;
using kinematics::Side;
using kinematics::ToolFrame;
using kinematics_test::arm;
using kinematics_test::robot;

constexpr unsigned kSeed = 20150101;

struct Case {
  Side side;
  ToolFrame frame;
};

class KdlAgreement : public ::testing::TestWithParam<Case> {};

TEST_P(KdlAgreement, FkAndJacobianMatchKdlAt1000RandomConfigurations) {
  const Case c = GetParam();
  const kinematics::Arm& a = arm(c.side);
  const KDL::Chain chain = kinematics_test::kdl_chain(robot().arm(c.side), c.frame);
  ASSERT_EQ(chain.getNrOfJoints(), 7u);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  KDL::JntArray qk(7);
  KDL::Frame f;
  KDL::Jacobian jk(7);
  kinematics::ArmData data;
  std::mt19937_64 rng(kSeed + static_cast<unsigned>(c.side) * 10 + static_cast<unsigned>(c.frame));
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  double worst_p = 0.0, worst_r = 0.0, worst_j = 0.0;
  for (int n = 0; n < 1000; ++n) {
    const JointVector q = kinematics_test::random_joints(a, rng);
    for (int i = 0; i < 7; ++i) qk(i) = q[i];
    ASSERT_GE(fk.JntToCart(qk, f), 0);
    ASSERT_GE(jac.JntToJac(qk, jk), 0);
    const kinematics::Pose& t = kinematics::forward(a, data, q, c.frame);
    for (int r = 0; r < 3; ++r) {
      worst_p = std::max(worst_p, std::abs(t.translation()[r] - f.p(r)));
      for (int k = 0; k < 3; ++k) worst_r = std::max(worst_r, std::abs(t.linear()(r, k) - f.M(r, k)));
    }
    const kinematics::Jacobian& j = kinematics::jacobian(a, data, q, c.frame);
    for (int r = 0; r < 6; ++r) {
      for (int k = 0; k < 7; ++k) worst_j = std::max(worst_j, std::abs(j(r, k) - jk(r, k)));
    }
  }
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_r, 1e-9);
  EXPECT_LT(worst_j, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(
    BothArmsAllFrames, KdlAgreement,
    ::testing::Values(Case{Side::kLeft, ToolFrame::kGripper}, Case{Side::kRight, ToolFrame::kGripper},
                      Case{Side::kLeft, ToolFrame::kHand}, Case{Side::kRight, ToolFrame::kHand},
                      Case{Side::kLeft, ToolFrame::kCamera}, Case{Side::kRight, ToolFrame::kCamera},
                      Case{Side::kLeft, ToolFrame::kWrist}));

// Small-angle rotation vector of R_a R_b^T.
Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

TEST(Jacobian, MatchesCentralFiniteDifferencesOfFk) {
  std::mt19937_64 rng(kSeed + 7);
  SCOPED_TRACE("seed " + std::to_string(kSeed + 7));
  const double h = 1e-6;
  for (Side side : {Side::kLeft, Side::kRight}) {
    const kinematics::Arm& a = arm(side);
    kinematics::ArmData data;
    for (int n = 0; n < 200; ++n) {
      const JointVector q = kinematics_test::random_joints(a, rng);
      const kinematics::Jacobian j = kinematics::jacobian(a, data, q, ToolFrame::kGripper);
      for (int i = 0; i < 7; ++i) {
        JointVector qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        const kinematics::Pose tp = kinematics::forward(a, data, qp, ToolFrame::kGripper);
        const kinematics::Pose tm = kinematics::forward(a, data, qm, ToolFrame::kGripper);
        const Eigen::Vector3d v = (tp.translation() - tm.translation()) / (2 * h);
        const Eigen::Vector3d w = rotation_vector(tp.linear() * tm.linear().transpose()) / (2 * h);
        EXPECT_LT((v - j.block<3, 1>(0, i)).norm(), 1e-7) << "joint " << i;
        EXPECT_LT((w - j.block<3, 1>(3, i)).norm(), 1e-7) << "joint " << i;
      }
    }
  }
}

TEST(Forward, NeutralPostureIsInFrontOfTheRobotWithArmsMirrored) {
  kinematics::ArmData data;
  JointVector q;
  for (int i = 0; i < 7; ++i) q[i] = robot().neutral[i];
  const Eigen::Vector3d pl =
      kinematics::forward(arm(Side::kLeft), data, q, ToolFrame::kGripper).translation();
  JointVector qr = q;
  // Mirroring about the x-z plane flips s0, e0, w0, w2 (the joints turning about axes in that plane).
  for (int i : {0, 2, 4, 6}) qr[i] = -q[i];
  const Eigen::Vector3d pr =
      kinematics::forward(arm(Side::kRight), data, qr, ToolFrame::kGripper).translation();
  EXPECT_GT(pl.x(), 0.4);
  EXPECT_GT(pl.y(), 0.1);
  EXPECT_NEAR(pl.x(), pr.x(), 1e-9);
  EXPECT_NEAR(pl.y(), -pr.y(), 1e-9);
  EXPECT_NEAR(pl.z(), pr.z(), 1e-9);
}

}  // namespace
