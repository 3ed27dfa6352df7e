// Inverse kinematics: random reachable targets (FK of random in-limit postures) are solved to
// 1e-6 m / 1e-5 rad inside the limits, KDL's FK of the answer agrees, the stalled-wrist posture
// gets a solution on the other branch, unreachable targets say so, and nothing allocates.

#include "kinematics/inverse_kinematics.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <kdl/chainfksolverpos_recursive.hpp>

#include "alloc_counter.hpp"
#include "kdl_chain.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/quaternion_error.hpp"
#include "test_config.hpp"
#include "test_robot.hpp"

namespace {

using kinematics::IkOptions;
using kinematics::IkResult;
using kinematics::JointVector;
using kinematics::Pose;
using kinematics::Side;
using kinematics::ToolFrame;
using kinematics_test::arm;
using kinematics_test::params;
using kinematics_test::robot;

constexpr unsigned kSeed = 20240611;
constexpr double kPositionTolerance = 1e-6;
constexpr double kOrientationTolerance = 1e-5;

// Postures a little inside the margin band, so every target is reachable within the bounds.
JointVector random_target_joints(const kinematics::Arm& a, std::mt19937_64& rng) {
  return kinematics_test::random_joints(a, rng, 0.01);
}

bool within_margin(const kinematics::Arm& a, const JointVector& q) {
  const double m = params().joint_limit_margin;
  for (int i = 0; i < kinematics::kArmJoints; ++i) {
    if (q[i] < a.lower()[i] + m - 1e-12 || q[i] > a.upper()[i] - m + 1e-12) return false;
  }
  return true;
}

// Position and rotation-angle distance between two poses.
std::pair<double, double> distance(const Pose& a, const Pose& b) {
  return {(a.translation() - b.translation()).norm(),
          kinematics::rotation_angle(Eigen::Quaterniond(a.linear()), Eigen::Quaterniond(b.linear()))};
}

Pose kdl_fk(const KDL::Chain& chain, const JointVector& q) {
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::JntArray qk(7);
  for (int i = 0; i < 7; ++i) qk(i) = q[i];
  KDL::Frame f;
  fk.JntToCart(qk, f);
  Pose p = Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    p.translation()[r] = f.p(r);
    for (int c = 0; c < 3; ++c) p.linear()(r, c) = f.M(r, c);
  }
  return p;
}

int worst_case_iterations(const IkOptions& o) {
  return (kinematics::kIkStructuredSeeds + o.random_seeds) * o.max_iterations;
}

class RandomTargets : public ::testing::TestWithParam<Side> {};

TEST_P(RandomTargets, MultiSeedSolvesAtLeast99PercentWithinLimitsAndKdlAgrees) {
  const Side side = GetParam();
  const kinematics::Arm& a = arm(side);
  const KDL::Chain chain = kinematics_test::kdl_chain(robot().arm(side), ToolFrame::kGripper);
  kinematics::ArmData data;
  const IkOptions o;
  std::mt19937_64 rng(kSeed + static_cast<unsigned>(side));
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  constexpr int kTargets = 600;
  int converged = 0, single_converged = 0, worst_iterations = 0;
  for (int n = 0; n < kTargets; ++n) {
    const Pose target = kinematics::forward(a, data, random_target_joints(a, rng), ToolFrame::kGripper);
    const JointVector start = kinematics_test::random_joints(a, rng);
    const IkResult r = kinematics::solve_ik_multi(a, data, params(), target, ToolFrame::kGripper, start, o);
    single_converged +=
        kinematics::solve_ik(a, data, params(), target, ToolFrame::kGripper, start, o).converged;
    worst_iterations = std::max(worst_iterations, r.iterations);
    ASSERT_TRUE(within_margin(a, r.q)) << "target " << n;
    EXPECT_NEAR(r.min_limit_margin, kinematics::limit_margin(a, r.q), 1e-15);
    // The reported errors are those of the returned posture.
    const auto [p_ours, o_ours] = distance(kinematics::forward(a, data, r.q, ToolFrame::kGripper), target);
    EXPECT_NEAR(p_ours, r.position_error_m, 1e-12);
    EXPECT_NEAR(o_ours, r.orientation_error_rad, 1e-9);
    if (!r.converged) continue;
    ++converged;
    EXPECT_LT(r.position_error_m, kPositionTolerance);
    EXPECT_LT(r.orientation_error_rad, kOrientationTolerance);
    const auto [p_kdl, o_kdl] = distance(kdl_fk(chain, r.q), target);
    EXPECT_LT(p_kdl, kPositionTolerance + 1e-9) << "target " << n;
    EXPECT_LT(o_kdl, kOrientationTolerance + 1e-9) << "target " << n;
  }
  EXPECT_GE(converged, static_cast<int>(std::ceil(0.99 * kTargets)));
  EXPECT_LE(worst_iterations, worst_case_iterations(o));
  // One seed alone ends against a limit about half the time: the reason for the seed set. A
  // regression in the iteration itself shows here first.
  EXPECT_GE(single_converged, static_cast<int>(0.45 * kTargets));
  std::printf("%s arm: multi-seed %d/%d, single seed %d/%d, worst %d iterations\n",
              side == Side::kLeft ? "left" : "right", converged, kTargets, single_converged, kTargets,
              worst_iterations);
}

INSTANTIATE_TEST_SUITE_P(BothArms, RandomTargets, ::testing::Values(Side::kLeft, Side::kRight));

TEST(InverseKinematics, SolvesEveryToolFrameFromNearbySeeds) {
  // From a seed near the answer (a servo's situation) one run suffices, for every frame.
  std::mt19937_64 rng(kSeed + 11);
  kinematics::ArmData data;
  std::normal_distribution<double> noise(0.0, 0.1);
  for (const ToolFrame frame :
       {ToolFrame::kWrist, ToolFrame::kHand, ToolFrame::kGripper, ToolFrame::kCamera}) {
    const kinematics::Arm& a = arm(Side::kRight);
    int converged = 0;
    for (int n = 0; n < 100; ++n) {
      const JointVector q_true = kinematics_test::random_joints(a, rng, 0.05);
      const Pose target = kinematics::forward(a, data, q_true, frame);
      JointVector seed = q_true;
      for (int i = 0; i < 7; ++i) seed[i] += noise(rng);
      const IkResult r = kinematics::solve_ik(a, data, params(), target, frame, seed);
      converged += r.converged;
      if (r.converged) {
        const auto [p, o] = distance(kinematics::forward(a, data, r.q, frame), target);
        EXPECT_LT(p, kPositionTolerance);
        EXPECT_LT(o, kOrientationTolerance);
      }
      EXPECT_TRUE(within_margin(a, r.q));
      EXPECT_EQ(r.seed_index, 0);
    }
    EXPECT_GE(converged, 97) << "frame " << static_cast<int>(frame);
  }
}

// The reported stall: the right arm's servo held w0 at its limit (3.059 - 0.02) with the
// gripper in front of a tilted valve.
JointVector stalled_posture() {
  JointVector q;
  q << -0.801, 0.183, -1.329, 1.894, 3.042, 0.827, -1.984;
  return q;
}

TEST(InverseKinematics, StalledWristGetsASolutionWithW0WellInside) {
  const kinematics::Arm& a = arm(Side::kRight);
  kinematics::ArmData data;
  const JointVector q0 = stalled_posture();
  // A pose past w0's limit on this branch: 2 cm on and tilted 0.3 rad about the gripper's y,
  // which the local iteration can only follow by pushing w0 further.
  const Pose here = kinematics::forward(a, data, q0, ToolFrame::kGripper);
  Pose target = here;
  target.linear() = here.linear() * Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  target.translation() += Eigen::Vector3d(0.02, 0.0, 0.01);
  // The local iteration from the stalled posture stays on its branch with w0 pinned at its bound.
  const IkResult local = kinematics::solve_ik(a, data, params(), target, ToolFrame::kGripper, q0);
  const double w0_bound = a.upper()[4] - params().joint_limit_margin;
  EXPECT_FALSE(local.converged);
  EXPECT_GT(local.q[4], w0_bound - 1e-9) << "w0 " << local.q[4];
  const IkResult r = kinematics::solve_ik_multi(a, data, params(), target, ToolFrame::kGripper, q0);
  ASSERT_TRUE(r.converged);
  EXPECT_LT(std::abs(r.q[4]), a.upper()[4] - 0.5) << "w0 " << r.q[4];
  EXPECT_GT(r.min_limit_margin, 0.1);
  EXPECT_GT(r.min_limit_margin, local.min_limit_margin + 0.05);
  EXPECT_TRUE(within_margin(a, r.q));
  // And the stalled pose itself: reachable from q0 as it is, but a better-margin branch is found.
  const IkResult same = kinematics::solve_ik_multi(a, data, params(), here, ToolFrame::kGripper, q0);
  ASSERT_TRUE(same.converged);
  EXPECT_LT(std::abs(same.q[4]), a.upper()[4] - 0.5) << "w0 " << same.q[4];
  EXPECT_NE(same.seed_index, 0);
}

TEST(InverseKinematics, UnreachableTargetsReportNotConverged) {
  std::mt19937_64 rng(kSeed + 3);
  kinematics::ArmData data;
  const IkOptions o;
  for (const Side side : {Side::kLeft, Side::kRight}) {
    const kinematics::Arm& a = arm(side);
    for (int n = 0; n < 20; ++n) {
      // Reachable orientation, position pushed 1.5 m further out from the shoulder than a reachable one.
      Pose target = kinematics::forward(a, data, random_target_joints(a, rng), ToolFrame::kGripper);
      const Eigen::Vector3d out = target.translation() - a.joint_origin(0).translation();
      target.translation() += 1.5 * out.normalized();
      const IkResult r =
          kinematics::solve_ik_multi(a, data, params(), target, ToolFrame::kGripper, a.middle(), o);
      EXPECT_FALSE(r.converged);
      EXPECT_GT(r.position_error_m, 0.1);
      EXPECT_TRUE(within_margin(a, r.q));
      EXPECT_LE(r.iterations, worst_case_iterations(o));
      EXPECT_TRUE(r.q.allFinite());
    }
  }
}

TEST(InverseKinematics, NonFiniteInputsNeverGiveANonFinitePosture) {
  const kinematics::Arm& a = arm(Side::kLeft);
  kinematics::ArmData data;
  Pose target = kinematics::forward(a, data, a.middle(), ToolFrame::kGripper);
  target.translation().x() = std::nan("");
  const IkResult r = kinematics::solve_ik_multi(a, data, params(), target, ToolFrame::kGripper, a.middle());
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(r.q.allFinite());
  JointVector bad_seed = a.middle();
  bad_seed[3] = std::nan("");
  const Pose good = kinematics::forward(a, data, a.middle(), ToolFrame::kGripper);
  const IkResult s = kinematics::solve_ik(a, data, params(), good, ToolFrame::kGripper, bad_seed);
  EXPECT_TRUE(s.q.allFinite());
  EXPECT_TRUE(s.converged);
}

TEST(InverseKinematics, SeedsAreInsideTheBoundsDeterministicAndTheFlipIsTheOtherWristBranch) {
  const kinematics::Arm& a = arm(Side::kRight);
  kinematics::ArmData data;
  std::array<JointVector, kinematics::kIkMaxSeeds> s1, s2;
  const IkOptions o;
  const JointVector q = stalled_posture();
  const int n = kinematics::ik_seeds(a, params(), q, o, s1);
  ASSERT_EQ(n, kinematics::kIkStructuredSeeds + o.random_seeds);
  ASSERT_EQ(kinematics::ik_seeds(a, params(), q, o, s2), n);
  for (int k = 0; k < n; ++k) {
    EXPECT_TRUE(within_margin(a, s1[k])) << "seed " << k;
    EXPECT_EQ(s1[k], s2[k]) << "seed " << k;
    for (int m = 0; m < k; ++m) EXPECT_GT((s1[k] - s1[m]).norm(), 1e-3) << k << " duplicates " << m;
  }
  // q is inside the bounds but for w0, which sits 3 mrad past the margin: clamped.
  EXPECT_NEAR(s1[0][4], a.upper()[4] - params().joint_limit_margin, 1e-12);
  // The flip: w0 and w2 half a turn round, w1 mirrored; the same pose up to the 1 cm w1 offset.
  EXPECT_NEAR(s1[1][4], s1[0][4] - M_PI, 1e-12);
  EXPECT_NEAR(s1[1][5], -s1[0][5], 1e-12);
  EXPECT_NEAR(s1[1][6], s1[0][6] + M_PI, 1e-12);
  const Pose p0 = kinematics::forward(a, data, s1[0], ToolFrame::kGripper);
  const auto [dp, dr] = distance(kinematics::forward(a, data, s1[1], ToolFrame::kGripper), p0);
  EXPECT_LT(dp, 0.03);
  EXPECT_LT(dr, 1e-9);
  // Other random_state, other random seeds; the structured ones stay.
  IkOptions other = o;
  other.random_state = 12345;
  kinematics::ik_seeds(a, params(), q, other, s2);
  EXPECT_EQ(s1[1], s2[1]);
  EXPECT_GT((s1[kinematics::kIkStructuredSeeds] - s2[kinematics::kIkStructuredSeeds]).norm(), 0.1);
}

TEST(InverseKinematics, AnytimeSearchSpreadsTheWorkAndEndsWithTheMultiSeedResult) {
  const kinematics::Arm& a = arm(Side::kLeft);
  kinematics::ArmData data;
  std::mt19937_64 rng(kSeed + 5);
  kinematics::IkSearch search(a, params());
  EXPECT_TRUE(search.done());  // nothing started
  for (int n = 0; n < 20; ++n) {
    const Pose target = kinematics::forward(a, data, random_target_joints(a, rng), ToolFrame::kGripper);
    const JointVector q = kinematics_test::random_joints(a, rng);
    const IkResult whole = kinematics::solve_ik_multi(a, data, params(), target, ToolFrame::kGripper, q);
    search.start(target, ToolFrame::kGripper, q);
    int calls = 0, last_iterations = 0;
    while (!search.step(10)) {
      ++calls;
      EXPECT_LE(search.result().iterations - last_iterations, 10);
      EXPECT_GT(search.result().iterations, last_iterations);
      last_iterations = search.result().iterations;
      ASSERT_LT(calls, 1000);
    }
    EXPECT_EQ(search.seeds_done(), search.seed_count());
    EXPECT_EQ(search.result().q, whole.q);
    EXPECT_EQ(search.result().iterations, whole.iterations);
    EXPECT_EQ(search.result().seed_index, whole.seed_index);
    EXPECT_EQ(search.result().converged, whole.converged);
    EXPECT_TRUE(search.step(10));  // done stays done
    EXPECT_EQ(search.result().q, whole.q);
  }
}

TEST(InverseKinematics, SufficientMarginStopsAtTheFirstGoodSolution) {
  const kinematics::Arm& a = arm(Side::kRight);
  kinematics::ArmData data;
  const JointVector q0 = stalled_posture();
  const Pose target = kinematics::forward(a, data, q0, ToolFrame::kGripper);
  IkOptions quick;
  quick.sufficient_margin = 0.0;  // any converged seed will do: seed 0 converges at once
  const IkResult first =
      kinematics::solve_ik_multi(a, data, params(), target, ToolFrame::kGripper, q0, quick);
  const IkResult best = kinematics::solve_ik_multi(a, data, params(), target, ToolFrame::kGripper, q0);
  ASSERT_TRUE(first.converged);
  EXPECT_EQ(first.seed_index, 0);
  EXPECT_LT(first.iterations, best.iterations);
  EXPECT_GE(best.min_limit_margin, first.min_limit_margin);
}

TEST(InverseKinematics, NothingAllocates) {
  const kinematics::Arm& a = arm(Side::kLeft);
  kinematics::ArmData data;
  std::mt19937_64 rng(kSeed + 9);
  Pose targets[8];
  JointVector starts[8];
  for (int n = 0; n < 8; ++n) {
    targets[n] = kinematics::forward(a, data, random_target_joints(a, rng), ToolFrame::kGripper);
    starts[n] = kinematics_test::random_joints(a, rng);
  }
  kinematics::IkSearch search(a, params());
  double sink = 0.0;
  testing_support::AllocationScope scope;
  for (int n = 0; n < 8; ++n) {
    sink += kinematics::solve_ik(a, data, params(), targets[n], ToolFrame::kGripper, starts[n]).q.sum();
    sink += kinematics::solve_ik_multi(a, data, params(), targets[n], ToolFrame::kGripper, starts[n]).q.sum();
    search.start(targets[n], ToolFrame::kGripper, starts[n]);
    while (!search.step(7)) {
    }
    sink += search.result().q.sum();
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
