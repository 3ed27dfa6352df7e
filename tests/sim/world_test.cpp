#include "sim/world.hpp"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/head.hpp"
#include "sim/model_errors.hpp"
#include "sim_fixture.hpp"

namespace {

using kinematics::Side;
using kinematics::ToolFrame;
using sim::JointVector;

sim::Scene quiet_paper() {
  sim::Scene s = sim_test::paper();
  s.robot.errors = sim::ModelErrors{};
  s.robot.encoder_noise = 0.0;
  return s;
}

JointVector random_q(const kinematics::Arm& arm, std::mt19937_64& rng) {
  JointVector q;
  for (int i = 0; i < 7; ++i) {
    std::uniform_real_distribution<double> u(arm.lower()[i], arm.upper()[i]);
    q[i] = u(rng);
  }
  return q;
}

TEST(World, ZeroModelErrorsGiveTheNominalForwardKinematics) {
  const std::uint64_t seed = 11;
  sim::World world(sim_test::robot(), quiet_paper(), seed);
  std::mt19937_64 rng(seed);
  for (Side side : {Side::kLeft, Side::kRight}) {
    const kinematics::Arm nominal(sim_test::robot().arm(side));
    kinematics::ArmData data;
    for (int k = 0; k < 50; ++k) {
      const JointVector q = random_q(nominal, rng);
      world.set_arm_position(side, q);
      for (ToolFrame f : {ToolFrame::kWrist, ToolFrame::kHand, ToolFrame::kGripper, ToolFrame::kCamera}) {
        const Eigen::Isometry3d expect = kinematics::forward(nominal, data, q, f);
        const Eigen::Isometry3d got = world.true_pose(side, f);
        EXPECT_LT((got.matrix() - expect.matrix()).cwiseAbs().maxCoeff(), 1e-12) << "seed " << seed;
      }
    }
  }
  const kinematics::Head head(sim_test::robot().head);
  world.set_head_position(0.7);
  EXPECT_LT((world.true_camera(sim::CameraId::kHead).matrix() - head.camera_pose(0.7).matrix())
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
}

TEST(World, ArmClearanceIsTheLeastDistanceBetweenTheTwoArmsCentreLines) {
  // Against a dense sampling of the same lines (s1 -> e1 -> w1 -> fingertips), from the
  // kinematics the world runs on, for random postures of both arms.
  const std::uint64_t seed = 5;
  sim::World world(sim_test::robot(), quiet_paper(), seed);
  std::mt19937_64 rng(seed);
  const kinematics::Arm left(sim_test::robot().arm(Side::kLeft)), right(sim_test::robot().arm(Side::kRight));
  auto line = [](const kinematics::Arm& arm, const JointVector& q) {
    kinematics::ArmData data;
    const Eigen::Vector3d tip = kinematics::forward(arm, data, q, ToolFrame::kGripper).translation();
    std::vector<Eigen::Vector3d> pts;
    const std::array<Eigen::Vector3d, 4> v = {data.joint_position[1], data.joint_position[3],
                                              data.joint_position[5], tip};
    for (int s = 0; s < 3; ++s)
      for (int k = 0; k <= 400; ++k) pts.push_back(v[s] + (v[s + 1] - v[s]) * (k / 400.0));
    return pts;
  };
  for (int trial = 0; trial < 40; ++trial) {
    const JointVector ql = random_q(left, rng), qr = random_q(right, rng);
    world.set_arm_position(Side::kLeft, ql);
    world.set_arm_position(Side::kRight, qr);
    double sampled = 1e9;
    for (const auto& p : line(left, ql))
      for (const auto& q : line(right, qr)) sampled = std::min(sampled, (p - q).norm());
    const double exact = world.arm_clearance();
    EXPECT_LE(exact, sampled + 1e-9) << trial;
    EXPECT_GT(exact, sampled - 0.004) << trial;  // samples every ~1 mm along links under 0.4 m
  }
}

TEST(World, ArmsCloserThanTwiceTheirRadiusAreACollisionAtEachOnset) {
  sim::World world(sim_test::robot(), quiet_paper(), 3);
  const double touch = 2.0 * world.scene().robot.arm_radius;
  ASSERT_GT(touch, 0.0);
  // Random postures of both arms, until one pair touches and one pair is well apart.
  std::mt19937_64 rng(3);
  const kinematics::Arm left(sim_test::robot().arm(Side::kLeft)), right(sim_test::robot().arm(Side::kRight));
  JointVector near_l, near_r, far_l, far_r;
  bool have_near = false, have_far = false;
  for (int k = 0; k < 2000 && !(have_near && have_far); ++k) {
    const JointVector ql = random_q(left, rng), qr = random_q(right, rng);
    world.set_arm_position(Side::kLeft, ql);
    world.set_arm_position(Side::kRight, qr);
    const double gap = world.arm_clearance();
    if (!have_near && gap < 0.5 * touch) {
      near_l = ql, near_r = qr, have_near = true;
    } else if (!have_far && gap > 2.0 * touch) {
      far_l = ql, far_r = qr, have_far = true;
    }
  }
  ASSERT_TRUE(have_near && have_far);
  auto arm_contacts = [&] {
    int n = 0;
    for (const sim::Collision& c : world.collisions()) {
      if (c.obstacle != sim::Obstacle::kOtherArm) continue;
      EXPECT_EQ(c.part, sim::GripperPart::kLink);
      EXPECT_EQ(c.valve, -1);
      EXPECT_GT(c.depth, 0.0);
      EXPECT_LE(c.depth, touch);
      ++n;
    }
    return n;
  };
  const int before = arm_contacts();
  world.set_arm_position(Side::kLeft, far_l);
  world.set_arm_position(Side::kRight, far_r);
  world.step(0.1);
  EXPECT_EQ(arm_contacts(), before);
  world.set_arm_position(Side::kLeft, near_l);
  world.set_arm_position(Side::kRight, near_r);
  world.step(0.1);  // a hundred internal steps touching: one onset
  EXPECT_EQ(arm_contacts(), before + 1);
  world.set_arm_position(Side::kLeft, far_l);
  world.set_arm_position(Side::kRight, far_r);
  world.step(0.01);
  world.set_arm_position(Side::kLeft, near_l);
  world.set_arm_position(Side::kRight, near_r);
  world.step(0.01);
  EXPECT_EQ(arm_contacts(), before + 2);
}

TEST(World, PaperModelErrorsAreAboutFiveMillimetresAtTheGripper) {
  // Baxter's quoted accuracy is about 5 mm (paper sec. 5.1); the paper scene's errors aim there.
  const sim::Scene scene = sim_test::paper();
  std::mt19937_64 rng(5);
  double sum = 0.0;
  int n = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto truth = sim::perturb_description(sim_test::robot(), scene.robot.errors, seed);
    for (Side side : {Side::kLeft, Side::kRight}) {
      const kinematics::Arm nominal(sim_test::robot().arm(side)), real(truth.arm(side));
      kinematics::ArmData a, b;
      for (int k = 0; k < 10; ++k) {
        const JointVector q = random_q(nominal, rng);
        sum +=
            (kinematics::forward(nominal, a, q).translation() - kinematics::forward(real, b, q).translation())
                .norm();
        ++n;
      }
    }
  }
  const double mean = sum / n;
  std::printf("mean gripper position error of the paper scene's true robot: %.2f mm\n", 1e3 * mean);
  EXPECT_GT(mean, 0.002);
  EXPECT_LT(mean, 0.008);
}

TEST(World, VelocityFollowsTheCommandWithAFirstOrderLag) {
  sim::World world(sim_test::robot(), quiet_paper(), 1);
  const double tau = world.scene().robot.actuator_lag_s;
  JointVector cmd = JointVector::Zero();
  cmd[2] = 0.5;
  const double q0 = world.true_arm(Side::kLeft)[2];
  // Refresh the command every 20 ms, as a controller would.
  for (int i = 0; i < static_cast<int>(std::round(tau / 0.01)); ++i) {
    world.set_arm_velocity(Side::kLeft, cmd);
    world.step(0.01);
  }
  EXPECT_NEAR(world.true_arm_velocity(Side::kLeft)[2], 0.5 * (1.0 - std::exp(-1.0)), 0.01);
  for (int i = 0; i < 100; ++i) {
    world.set_arm_velocity(Side::kLeft, cmd);
    world.step(0.01);
  }
  EXPECT_NEAR(world.true_arm_velocity(Side::kLeft)[2], 0.5, 1e-3);
  // Position is the integral: 0.5 (t - tau (1 - e^{-t/tau})).
  const double t = world.time();
  EXPECT_NEAR(world.true_arm(Side::kLeft)[2] - q0, 0.5 * (t - tau * (1.0 - std::exp(-t / tau))), 2e-3);
  // Other joints did not move.
  EXPECT_NEAR(world.true_arm_velocity(Side::kLeft)[0], 0.0, 1e-12);
}

TEST(World, VelocityAndPositionLimitsHold) {
  sim::World world(sim_test::robot(), quiet_paper(), 1);
  const kinematics::Arm arm(sim_test::robot().arm(Side::kRight));
  JointVector cmd = JointVector::Constant(10.0);
  double max_speed = 0.0;
  for (int i = 0; i < 500; ++i) {
    world.set_arm_velocity(Side::kRight, cmd);
    world.step(0.02);
    const JointVector& q = world.true_arm(Side::kRight);
    for (int j = 0; j < 7; ++j) {
      ASSERT_LE(q[j], arm.upper()[j]);
      ASSERT_GE(q[j], arm.lower()[j]);
      max_speed =
          std::max(max_speed, std::abs(world.true_arm_velocity(Side::kRight)[j]) / arm.velocity_limit()[j]);
    }
  }
  EXPECT_LE(max_speed, 1.0 + 1e-12);
  EXPECT_GT(max_speed, 0.99);  // it did reach the limit
  for (int j = 0; j < 7; ++j)
    EXPECT_DOUBLE_EQ(world.true_arm(Side::kRight)[j], arm.upper()[j]) << "joint " << j;
}

TEST(World, StaleCommandsStopTheArm) {
  sim::World world(sim_test::robot(), quiet_paper(), 1);
  JointVector cmd = JointVector::Zero();
  cmd[0] = 0.3;
  world.set_arm_velocity(Side::kLeft, cmd);
  world.step(0.1);
  EXPECT_GT(world.true_arm_velocity(Side::kLeft)[0], 0.2);
  world.step(1.0);  // no fresh command past command_timeout_s
  EXPECT_NEAR(world.true_arm_velocity(Side::kLeft)[0], 0.0, 1e-4);
}

TEST(World, HeadTargetIsReachedAtBoundedSpeed) {
  sim::World world(sim_test::robot(), quiet_paper(), 1);
  world.set_head_target(1.0);
  double max_v = 0.0;
  for (int i = 0; i < 300; ++i) {
    world.step(0.02);
    max_v = std::max(max_v, std::abs(world.true_head_velocity()));
  }
  EXPECT_NEAR(world.true_head(), 1.0, 1e-3);
  EXPECT_LE(max_v, sim_test::robot().head.pan.velocity + 1e-12);
  world.set_head_target(5.0);  // beyond the limit: clamped
  world.step(6.0);
  EXPECT_NEAR(world.true_head(), sim_test::robot().head.pan.upper, 1e-3);
}

TEST(World, EncoderNoiseHasTheConfiguredSpread) {
  sim::Scene s = quiet_paper();
  s.robot.encoder_noise = 1e-3;
  sim::World world(sim_test::robot(), s, 3);
  double sum = 0.0, sq = 0.0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double e = world.read_arm(Side::kLeft).position[3] - world.true_arm(Side::kLeft)[3];
    sum += e;
    sq += e * e;
  }
  EXPECT_NEAR(sum / n, 0.0, 1e-4);
  EXPECT_NEAR(std::sqrt(sq / n), 1e-3, 1e-4);
}

TEST(World, SameSeedSameHistoryOtherSeedOtherRobot) {
  auto run = [](std::uint64_t seed) {
    sim::World world(sim_test::robot(), sim_test::paper(), seed);
    JointVector cmd;
    cmd << 0.2, -0.1, 0.3, 0.2, -0.4, 0.1, 0.5;
    std::vector<double> out;
    for (int i = 0; i < 50; ++i) {
      world.set_arm_velocity(Side::kLeft, cmd);
      world.step(0.02);
      const auto r = world.read_arm(Side::kLeft);
      for (int j = 0; j < 7; ++j) out.push_back(r.position[j]);
    }
    const Eigen::Vector3d p = world.true_pose(Side::kLeft, ToolFrame::kGripper).translation();
    for (int j = 0; j < 3; ++j) out.push_back(p[j]);
    return out;
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
}

TEST(World, StepAndReadingsDoNotAllocate) {
  sim::World world(sim_test::robot(), sim_test::paper(), 2);
  JointVector cmd = JointVector::Constant(0.1);
  world.step(0.02);
  testing_support::AllocationScope scope;
  for (int i = 0; i < 100; ++i) {
    world.set_arm_velocity(Side::kLeft, cmd);
    world.set_arm_velocity(Side::kRight, -cmd);
    world.set_head_velocity(0.2);
    world.step(0.02);
    (void)world.read_arm(Side::kLeft);
    (void)world.read_head();
    sim::OperatorEvent e;
    while (world.poll_event(e)) {
    }
  }
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
