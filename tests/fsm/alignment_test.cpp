// Steps 4-5: the filter of sec. 4 and the alignment poses, checked against eqs. (1)-(6).
#include "fsm/alignment.hpp"

#include <random>

#include <gtest/gtest.h>

#include "fsm/sample_filter.hpp"
#include "ordered_draw.hpp"

namespace {

fsm::ValveEstimate valve_facing(const Eigen::Vector3d& p, double alpha, double beta) {
  // The normal toward the robot with pitch alpha (up) and yaw beta (to the robot's left).
  fsm::ValveEstimate v;
  v.valid = true;
  v.p_base = p;
  v.n_base = Eigen::Vector3d(-1.0, std::tan(beta), std::tan(alpha)).normalized();
  v.led_base = v.n_base.unitOrthogonal();
  v.alpha = alpha;
  v.beta = beta;
  return v;
}

}  // namespace

TEST(Alignment, NormalAnglesFollowEquationsOneAndTwo) {
  double a = 1, b = 1;
  fsm::normal_angles(Eigen::Vector3d(0, 0, -1), a, b);
  EXPECT_NEAR(a, 0.0, 1e-12);
  EXPECT_NEAR(b, 0.0, 1e-12);
  // Tilted up (toward -y_cam) by 0.3 rad: alpha = 0.3; toward -x_cam by 0.2: beta = 0.2.
  fsm::normal_angles(Eigen::Vector3d(0, -std::sin(0.3), -std::cos(0.3)), a, b);
  EXPECT_NEAR(a, 0.3, 1e-12);
  fsm::normal_angles(Eigen::Vector3d(-std::sin(0.2), 0, -std::cos(0.2)), a, b);
  EXPECT_NEAR(b, 0.2, 1e-12);
}

TEST(Alignment, GeometricPoseLiesOnThePapersCorrectedLine) {
  // With the camera aligned and centred at distance d, eqs. (4)-(5) put the end effector at
  // [0, y_d, z_d] from p0 (offsets aside), and eq. (6) points it along -n: the same normal line
  // that alignment_pose() uses.
  const Eigen::Vector3d valve(0.8, 0.25, 0.1);
  const double d = 0.4;
  for (double alpha : {-0.5, -0.1, 0.0, 0.3, 0.6}) {
    for (double beta : {-0.4, 0.0, 0.2, 0.5}) {
      const auto v = valve_facing(valve, alpha, beta);
      const Eigen::Vector3d p0 = valve - d * Eigen::Vector3d::UnitX();  // camera centred at d
      const fsm::PaperAlignment pa = fsm::paper_alignment(p0, alpha, beta, 0.0, d, 0.0, 0.0);
      EXPECT_NEAR(pa.z_d, d * std::tan(alpha), 1e-12);
      EXPECT_NEAR(pa.y_d, d * std::tan(beta), 1e-12);
      // The paper's point is on the normal line through the valve centre.
      const Eigen::Vector3d rel = pa.p_be - valve;
      EXPECT_LT(rel.cross(v.n_base).norm(), 1e-9) << alpha << " " << beta;
      const double standoff = rel.norm();
      const Eigen::Matrix3d r = fsm::gripper_rotation(v, 4, 0.0, Eigen::Matrix3d::Identity());
      const kinematics::Pose g = fsm::alignment_pose(v, standoff, r);
      EXPECT_LT((g.translation() - pa.p_be).norm(), 1e-9);
      // The approach axis agrees with eq. (6) to first order (the paper composes the tilts).
      const Eigen::Vector3d z_paper = pa.R_be.col(2);
      EXPECT_GT(z_paper.dot(-v.n_base), std::cos(0.1 + 0.5 * std::abs(alpha * beta)));
      EXPECT_LT((g.linear().col(2) + v.n_base).norm(), 1e-12);
    }
  }
}

TEST(Alignment, FingersGoMidwayBetweenSpokes) {
  const auto v = valve_facing({0.8, 0.0, 0.1}, 0.2, -0.3);
  const Eigen::Vector3d led = (v.led_base - v.led_base.dot(v.n_base) * v.n_base).normalized();
  for (double offset : {0.0, 0.3}) {
    const Eigen::Matrix3d r = fsm::gripper_rotation(v, 4, offset, Eigen::Matrix3d::Identity());
    // Angle of the finger axis from the LED, about the approach axis, modulo the spoke spacing.
    const Eigen::Vector3d y = r.col(1);
    const double a = std::atan2(led.cross(y).dot(r.col(2)), led.dot(y));
    const double m = std::fmod(a - offset + 4 * M_PI, M_PI / 2.0);
    EXPECT_NEAR(m, M_PI / 4.0, 1e-9);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  }
}

TEST(Alignment, NearestSymmetricSolutionIsChosen) {
  const auto v = valve_facing({0.8, 0.0, 0.1}, 0.0, 0.0);
  const Eigen::Matrix3d a = fsm::gripper_rotation(v, 4, 0.0, Eigen::Matrix3d::Identity());
  // Starting from a orientation close to `a`, the same solution comes back.
  const Eigen::Matrix3d near = Eigen::AngleAxisd(0.2, a.col(2)).toRotationMatrix() * a;
  const Eigen::Matrix3d b = fsm::gripper_rotation(v, 4, 0.0, near);
  EXPECT_LT((a - b).norm(), 1e-9);
}

TEST(Alignment, TheRollLeavesTheLastJointRoomForTheWholeTurn) {
  const auto v = valve_facing({0.8, 0.0, 0.1}, 0.1, -0.2);
  // The gripper already on -n, 20 degrees of roll away from a mid-gap solution.
  const Eigen::Matrix3d mid = fsm::gripper_rotation(v, 4, 0.0, Eigen::Matrix3d::Identity());
  const Eigen::Matrix3d current = Eigen::AngleAxisd(0.35, mid.col(2)).toRotationMatrix() * mid;
  // The roll each candidate asks of the last joint, from `current`.
  auto roll_of = [&](const Eigen::Matrix3d& r) {
    return std::atan2(current.col(1).cross(r.col(1)).dot(r.col(2)), current.col(1).dot(r.col(1)));
  };
  // 90 degrees asked, the play and the slip allowance: 2.43 rad of 6.1 fits from anywhere.
  for (double turn : {2.43, -2.43, 1.0, -1.0}) {
    for (double q_now : {-2.95, -1.5, 0.0, 1.5, 2.95}) {
      fsm::WristRoom room;
      room.q_now = q_now;
      room.turn_rad = turn;
      const fsm::Grip g = fsm::gripper_rotation(v, 4, 0.0, current, room);
      EXPECT_TRUE(g.has_room) << q_now << " " << turn;
      EXPECT_NEAR(std::remainder(g.roll_rad - roll_of(g.rotation), 2.0 * M_PI), 0.0, 1e-9);
      const double q_at = q_now + g.roll_rad;
      const double q_end = q_at + turn;
      EXPECT_GE(std::min(q_at, q_end), room.lower + room.min_margin - 1e-9) << q_now << " " << turn;
      EXPECT_LE(std::max(q_at, q_end), room.upper - room.min_margin + 1e-9) << q_now << " " << turn;
      // Still midway between spokes, pointing into the wheel.
      EXPECT_LT((g.rotation.col(2) + v.n_base).norm(), 1e-12);
      // From the middle of the range the servo's own roll is enough.
      if (std::abs(q_now) < 0.1) {
        EXPECT_LE(std::abs(g.roll_rad), fsm::kLargestServoRoll);
      }
    }
  }
  // With room to spare the nearest solution is kept (the joint turns least).
  fsm::WristRoom ample;
  ample.turn_rad = 0.5;
  EXPECT_LT((fsm::gripper_rotation(v, 4, 0.0, current, ample).rotation - mid).norm(), 1e-9);
  // More than the joint's whole range cannot fit: the roomiest is offered, and said to be short.
  fsm::WristRoom huge;
  huge.turn_rad = 6.0;
  EXPECT_FALSE(fsm::gripper_rotation(v, 4, 0.0, current, huge).has_room);
  // The axis sign mirrors the choice: a joint turning the tool the other way needs room above.
  fsm::WristRoom mirrored;
  mirrored.q_now = -2.9;
  mirrored.axis_sign = -1.0;
  mirrored.turn_rad = -2.2;  // the joint itself turns up by 2.2 rad
  const fsm::Grip g = fsm::gripper_rotation(v, 4, 0.0, current, mirrored);
  ASSERT_TRUE(g.has_room);
  const double q_at = mirrored.q_now - g.roll_rad;
  EXPECT_GE(q_at, mirrored.lower + mirrored.min_margin - 1e-9);
  EXPECT_LE(q_at + 2.2, mirrored.upper - mirrored.min_margin + 1e-9);
}

TEST(SampleFilter, GatesAndDropsOutliersBeyondTwoSigma) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.002);
  fsm::SampleFilter f;
  const Eigen::Vector3d truth(0.8, 0.2, 0.1);
  for (int i = 0; i < 40; ++i) {
    fsm::HandView s;
    s.fresh = true;
    s.has_pose = true;
    s.lit_sets = 1;
    s.p_base = truth + valved_test::draw3(noise, rng);
    s.n_base = Eigen::Vector3d(-1, 0, 0);
    s.led_base =
        Eigen::AngleAxisd(0.1 + (i % 4) * M_PI / 2, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ();
    s.alpha = 0.05;
    s.beta = -0.02;
    ASSERT_TRUE(f.add(s));
  }
  fsm::HandView wild;
  wild.has_pose = true;
  wild.p_base = truth + Eigen::Vector3d(0.05, 0, 0);  // a gross outlier
  wild.n_base = Eigen::Vector3d(-1, 0, 0);
  wild.led_base = Eigen::Vector3d::UnitZ();
  f.add(wild);
  fsm::HandView gated = wild;
  gated.p_base = truth + Eigen::Vector3d(0, 0.5, 0);
  gated.alpha = 1.4;  // beyond the 1.3 rad gate
  f.add(gated);
  const fsm::ValveEstimate e = f.result(1.3, 2.0, 10, 4);
  ASSERT_TRUE(e.valid);
  EXPECT_LE(e.samples_used, 40);
  EXPECT_LT((e.p_base - truth).norm(), 0.0015) << e.p_base.transpose();
  // The LED direction averages modulo the 90 degree symmetry.
  const Eigen::Vector3d expected =
      Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ();
  const double a =
      std::atan2(expected.cross(e.led_base).dot(Eigen::Vector3d::UnitX()), expected.dot(e.led_base));
  EXPECT_NEAR(std::remainder(a, M_PI / 2.0), 0.0, 1e-6);
}

TEST(SampleFilter, TooFewSurvivorsGiveNoEstimate) {
  fsm::SampleFilter f;
  fsm::HandView s;
  s.has_pose = true;
  s.alpha = 1.5;
  for (int i = 0; i < 10; ++i) f.add(s);
  EXPECT_FALSE(f.result(1.3, 2.0, 5, 4).valid);
}
