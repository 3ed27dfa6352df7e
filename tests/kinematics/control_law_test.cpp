// The control law of sec. 5.2 in closed loop, its parts, and the other motions of sec. 4.

#include "kinematics/control_law.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "closed_loop.hpp"
#include "kinematics/jacobian.hpp"
#include "kinematics/quaternion_error.hpp"
#include "test_config.hpp"
#include "test_robot.hpp"

namespace {

using kinematics::JointVector;
using kinematics::Pose;
using kinematics::Side;
using kinematics::ToolFrame;
using kinematics_test::arm;
using kinematics_test::params;

constexpr unsigned kSeed = 42;

TEST(QuaternionError, IsSinHalfAngleAboutTheAxisFromCurrentToDesired) {
  const Eigen::Quaterniond current(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Vector3d axis = Eigen::Vector3d(-1, 0.5, 0.2).normalized();
  const Eigen::Quaterniond desired = Eigen::Quaterniond(Eigen::AngleAxisd(0.8, axis)) * current;
  const Eigen::Vector3d e = kinematics::quaternion_error(current, desired);
  EXPECT_NEAR((e - std::sin(0.4) * axis).norm(), 0.0, 1e-12);
  EXPECT_NEAR(kinematics::rotation_angle(current, desired), 0.8, 1e-12);
  // -Q_d is the same rotation: same error, the short way round.
  Eigen::Quaterniond flipped = desired;
  flipped.coeffs() *= -1.0;
  EXPECT_NEAR((kinematics::quaternion_error(current, flipped) - e).norm(), 0.0, 1e-12);
  EXPECT_NEAR(kinematics::quaternion_error(current, current).norm(), 0.0, 1e-15);
}

TEST(JointLimitGradient, IsTheGradientOfTheMidRangeFunctional) {
  const kinematics::Arm& a = arm(Side::kLeft);
  const auto functional = [&](const JointVector& q) {
    const JointVector r = (q - a.middle()).cwiseQuotient(a.upper() - a.lower());
    return -r.squaredNorm() / (2.0 * kinematics::kArmJoints);
  };
  std::mt19937_64 rng(kSeed);
  for (int n = 0; n < 50; ++n) {
    const JointVector q = kinematics_test::random_joints(a, rng);
    const JointVector g = kinematics::joint_limit_gradient(a, q);
    for (int i = 0; i < kinematics::kArmJoints; ++i) {
      JointVector qp = q, qm = q;
      qp[i] += 1e-6;
      qm[i] -= 1e-6;
      EXPECT_NEAR(g[i], (functional(qp) - functional(qm)) / 2e-6, 1e-8);
      // It points towards mid-range.
      EXPECT_LE(g[i] * (q[i] - a.middle()[i]), 0.0);
    }
  }
}

TEST(Damping, IsErrorOverManipulabilityWithinTheConfiguredBounds) {
  kinematics::ControllerParams p;
  p.damping_min = 1e-3;
  p.damping_max = 0.05;
  EXPECT_DOUBLE_EQ(kinematics::damping_factor(0.002, 0.1, p), 0.02);
  EXPECT_DOUBLE_EQ(kinematics::damping_factor(1.0, 0.1, p), 0.05);
  EXPECT_DOUBLE_EQ(kinematics::damping_factor(1e-6, 0.1, p), 1e-3);
  EXPECT_DOUBLE_EQ(kinematics::damping_factor(0.1, 0.0, p), 0.05);
}

// Time the gains predict for one target, and the bound the test holds the loop to.
//
// Near the target lambda -> damping_min and J J* -> I, so the loop is decoupled and linear:
//   position:    d/dt e_p = -kp e_p                  -> T_p = ln(|e_p0| / tol_p) / kp
//   orientation: |e_o| = sin(theta/2) and w = ko e_o -> d/dt theta = -ko sin(theta/2), which is
//                -(ko/2) theta for small theta       -> T_o = ln(theta_0 / tol_o) / (ko/2)
// Away from it, three effects only slow the loop, each bounded:
//   * sin(x) >= (2/pi) x on [0, pi/2]: at theta = pi the rate is 2/pi of the linear one,
//     so the nonlinearity costs at most a factor pi/2 on T_o;
//   * damping: lambda <= damping_max scales each singular direction's rate by
//     s^2/(s^2+lambda^2); with the targets kept at w(q) >= 0.02 this costs at most a few seconds;
//   * velocity scaling (caps of 1 rad/s, joint moves up to 1/4 of a range, ~1.5 rad) holds the
//     loop back for at most ~2 s at the start.
// Bound: (pi/2) max(T_p, T_o) + 10 s of transient allowance.
double predicted_time_s(const kinematics::ControllerParams& p, double e_p0, double theta0) {
  const double t_p = std::log(std::max(e_p0, p.position_tolerance_m) / p.position_tolerance_m) / p.kp;
  const double t_o =
      std::log(std::max(theta0, p.orientation_tolerance_rad) / p.orientation_tolerance_rad) / (p.ko / 2.0);
  return std::max(t_p, t_o);
}
double time_bound_s(const kinematics::ControllerParams& p, double e_p0, double theta0) {
  return M_PI / 2.0 * predicted_time_s(p, e_p0, theta0) + 10.0;
}

TEST(ClosedLoop, Converges500RandomReachableTargetsWithinTheGainsBoundAndLimits) {
  // The configured gains and limits; the issue's tolerances (the config's 0.0035 rad is a hair
  // above 0.2 deg).
  kinematics::ControllerParams p = params();
  p.position_tolerance_m = 1e-3;
  p.orientation_tolerance_rad = 0.2 * M_PI / 180.0;
  std::mt19937_64 rng(kSeed);
  kinematics::ArmData data;
  int converged = 0, tried = 0;
  std::string failures;
  double worst_ratio = 0.0;
  while (tried < 500) {
    const Side side = tried % 2 == 0 ? Side::kLeft : Side::kRight;
    const kinematics::Arm& a = arm(side);
    // Reachable by construction: the target is the FK of joints inside the limits (10% inset),
    // away from singular postures (those have their own tests).
    const JointVector q_target = kinematics_test::random_joints(a, rng, 0.1);
    if (kinematics::manipulability(kinematics::jacobian(a, data, q_target, ToolFrame::kGripper)) < 0.02)
      continue;
    // Start within limits, a quarter of each range at most from the target's joints.
    const JointVector q_rand = kinematics_test::random_joints(a, rng);
    const JointVector q_start = q_target + 0.25 * (q_rand - q_target);
    const Pose target = kinematics::forward(a, data, q_target, ToolFrame::kGripper);
    const Pose start = kinematics::forward(a, data, q_start, ToolFrame::kGripper);
    const double e_p0 = (target.translation() - start.translation()).norm();
    const double theta0 =
        kinematics::rotation_angle(Eigen::Quaterniond(start.linear()), Eigen::Quaterniond(target.linear()));
    const double bound = time_bound_s(p, e_p0, theta0);
    const auto r = kinematics_test::run_loop(a, p, q_start, target, bound);
    ++tried;
    EXPECT_FALSE(r.position_limit_violated) << "target " << tried << " seed " << kSeed;
    EXPECT_FALSE(r.velocity_limit_violated) << "target " << tried << " seed " << kSeed;
    if (r.converged) {
      ++converged;
      EXPECT_LT(r.last.position_error_m, 1e-3);
      EXPECT_LT(r.last.orientation_error_rad, 0.2 * M_PI / 180.0);
      worst_ratio = std::max(worst_ratio, r.time_s / predicted_time_s(p, e_p0, theta0));
    } else {
      failures += " #" + std::to_string(tried) + " (e " + std::to_string(r.last.position_error_m) +
                  " m, held " + std::to_string(r.last.held_joints) + ")";
    }
  }
  std::printf("converged %d/500, worst time / predicted %.2f\n", converged, worst_ratio);
  // A local method can end in a joint-limit local minimum; allow at most 1% of those, no more.
  EXPECT_GE(converged, 495) << "seed " << kSeed << "; not converged:" << failures;
}

// Runs the loop and reports qdot's largest step-to-step change and magnitude.
struct Smoothness {
  double max_jump = 0.0;
  double max_speed = 0.0;
  bool finite = true;
};
Smoothness run_near(const kinematics::Arm& a, const JointVector& q0, const Pose& target, double seconds) {
  const kinematics::ControllerParams& p = params();
  kinematics::ArmData data;
  JointVector q = q0, prev = JointVector::Zero();
  Smoothness s;
  for (int k = 0; k < static_cast<int>(seconds / p.period_s); ++k) {
    const auto step = kinematics::control_step(a, data, p, q, target, ToolFrame::kGripper);
    s.finite = s.finite && step.qdot.allFinite();
    s.max_speed = std::max(s.max_speed, step.qdot.cwiseAbs().maxCoeff());
    if (k > 0) s.max_jump = std::max(s.max_jump, (step.qdot - prev).cwiseAbs().maxCoeff());
    prev = step.qdot;
    q += step.qdot * p.period_s;
  }
  return s;
}

TEST(SpeedFloor, EndsTheRegulationTailInFiniteTimeAndStaysContinuous) {
  const kinematics::Arm& a = arm(Side::kLeft);
  kinematics::ControllerParams paper = params();
  paper.min_speed_m_s = 0.0;
  paper.min_angular_speed_rad_s = 0.0;
  kinematics::ControllerParams floored = paper;
  floored.min_speed_m_s = 0.01;
  floored.min_angular_speed_rad_s = 0.05;
  JointVector q;
  q << 0.3, -0.5, 0.1, 1.2, 0.2, 0.9, 0.1;
  kinematics::ArmData data;
  const Pose start = kinematics::forward(a, data, q, ToolFrame::kGripper);
  Pose target = start;
  target.translation() += Eigen::Vector3d(0.002, -0.002, 0.001);
  target.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d(1, 1, 0).normalized()) * start.linear();
  // eq. (11) alone: the 0.02 rad decays at ko/2 to the 0.0035 tolerance, ~5 s; at the floor,
  // (0.02 - 0.0035) / 0.05 ~ 0.35 s.
  const kinematics_test::LoopResult slow = kinematics_test::run_loop(a, paper, q, target, 20.0);
  const kinematics_test::LoopResult fast = kinematics_test::run_loop(a, floored, q, target, 20.0);
  ASSERT_TRUE(slow.converged);
  ASSERT_TRUE(fast.converged);
  EXPECT_GT(slow.time_s, 3.0);
  EXPECT_LT(fast.time_s, 0.6);
  EXPECT_FALSE(fast.velocity_limit_violated);
  EXPECT_FALSE(fast.position_limit_violated);
  // No overshoot: each error only shrinks on the way.
  JointVector qk = q;
  double last_p = 1e9, last_o = 1e9;
  for (int k = 0; k < 100; ++k) {
    const kinematics::ControlStep st = kinematics::control_step(a, data, floored, qk, target);
    if (st.converged) break;
    EXPECT_LE(st.position_error_m, last_p + 1e-9) << "step " << k;
    EXPECT_LE(st.orientation_error_rad, last_o + 1e-9) << "step " << k;
    last_p = st.position_error_m;
    last_o = st.orientation_error_rad;
    qk += st.qdot * floored.period_s;
  }
  // Continuous where an error crosses its tolerance (the floor falls linearly inside it): the
  // command neither jumps as a pose converges nor chatters about it.
  for (const bool angular : {false, true}) {
    JointVector qdot[2];
    for (int side = 0; side < 2; ++side) {
      const double f = side == 0 ? 0.999 : 1.001;
      Pose t = start;
      if (angular) {
        t.linear() = Eigen::AngleAxisd(f * floored.orientation_tolerance_rad, Eigen::Vector3d::UnitZ()) *
                     start.linear();
      } else {
        t.translation() += f * floored.position_tolerance_m * Eigen::Vector3d::UnitX();
      }
      qdot[side] = kinematics::control_step(a, data, floored, q, t).qdot;
    }
    EXPECT_LT((qdot[1] - qdot[0]).norm(), 0.01 * qdot[1].norm()) << (angular ? "angular" : "linear");
    EXPECT_GT(qdot[1].norm(), 0.0);
  }
}

TEST(Singularity, StretchedArmGivesBoundedSmoothQdot) {
  const kinematics::Arm& a = arm(Side::kLeft);
  kinematics::ArmData data;
  JointVector q = JointVector::Zero();  // s1 = e1 = w1 = 0: the arm straight out from the shoulder
  JointVector neutral;
  neutral << 0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0;
  const double w_neutral =
      kinematics::manipulability(kinematics::jacobian(a, data, neutral, ToolFrame::kGripper));
  // The link offsets keep it from being exactly singular; it is within 10% of it.
  EXPECT_LT(kinematics::manipulability(kinematics::jacobian(a, data, q, ToolFrame::kGripper)),
            0.1 * w_neutral);
  Pose target = kinematics::forward(a, data, q, ToolFrame::kGripper);
  target.translation() += Eigen::Vector3d(0.05, 0.02, -0.03);  // partly along the lost direction
  const Smoothness s = run_near(a, q, target, 5.0);
  EXPECT_TRUE(s.finite);
  EXPECT_LE(s.max_speed, params().joint_speed_limit + 1e-12);
  // Smooth: no step changes qdot by more than 0.25 rad/s (a cap-to-cap flip would be 2).
  EXPECT_LT(s.max_jump, 0.25);
}

TEST(Singularity, AlignedWristAxesGiveBoundedSmoothQdot) {
  const kinematics::Arm& a = arm(Side::kRight);
  kinematics::ArmData data;
  JointVector q;
  q << 0.2, -0.6, 0.1, 1.2, 0.3, 0.0, -0.4;  // w1 = 0: w0 and w2 axes aligned
  Pose target = kinematics::forward(a, data, q, ToolFrame::kGripper);
  target.linear() = target.linear() * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Smoothness s = run_near(a, q, target, 5.0);
  EXPECT_TRUE(s.finite);
  EXPECT_LE(s.max_speed, params().joint_speed_limit + 1e-12);
  EXPECT_LT(s.max_jump, 0.25);
}

TEST(Unreachable, EndsStillAtTheClosestPoseAndIsNotConverged) {
  const kinematics::ControllerParams& p = params();
  const kinematics::Arm& a = arm(Side::kLeft);
  kinematics::ArmData data;
  JointVector q0;
  q0 << 0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0;
  Pose target = kinematics::forward(a, data, q0, ToolFrame::kGripper);
  const Eigen::Vector3d shoulder = data.joint_position[1];
  target.translation() = shoulder + Eigen::Vector3d(1.6, 0.3, 0.0);  // reach is ~1.2 m
  // The nearest of 20000 random postures within the limits; the target takes its orientation,
  // so "closest pose" is a position question.
  std::mt19937_64 rng(kSeed);
  double best = 1e9;
  for (int n = 0; n < 20000; ++n) {
    const JointVector qr = kinematics_test::random_joints(a, rng);
    const Pose t = kinematics::forward(a, data, qr, ToolFrame::kGripper);
    const double d = (t.translation() - target.translation()).norm();
    if (d < best) {
      best = d;
      target.linear() = t.linear();
    }
  }
  JointVector q = q0;
  std::vector<double> err;
  std::vector<double> speed;
  bool violated = false;
  for (int k = 0; k < 1500; ++k) {  // 30 s
    const auto s = kinematics::control_step(a, data, p, q, target, ToolFrame::kGripper);
    EXPECT_FALSE(s.converged);
    err.push_back(s.position_error_m);
    speed.push_back(s.qdot.norm());
    q += s.qdot * p.period_s;
    violated = violated || !a.within_limits(q);
  }
  EXPECT_FALSE(violated);
  EXPECT_LT(err.back(), err.front());
  // No oscillation: over the last 10 s the error never rises and the arm comes to rest.
  for (std::size_t k = err.size() - 500; k + 1 < err.size(); ++k) EXPECT_LE(err[k + 1], err[k] + 1e-6) << k;
  EXPECT_LT(speed.back(), 0.02);
  // Closest: within 1 cm of the nearest sampled posture (or nearer).
  EXPECT_LT(err.back(), best + 0.01) << "seed " << kSeed << " q " << q.transpose();
}

TEST(Limits, TargetBeyondAJointLimitHoldsTheJointAndNeverCrossesIt) {
  const kinematics::ControllerParams& p = params();
  const kinematics::Arm& a = arm(Side::kLeft);
  kinematics::ArmData data;
  JointVector q0;
  q0 << 1.4, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0;
  JointVector q_far = q0;
  q_far[0] = 2.4;  // s0 beyond its 1.70 limit: the task pulls it there
  const Pose target = kinematics::forward(a, data, q_far, ToolFrame::kGripper);
  JointVector q = q0;
  bool held_seen = false;
  for (int k = 0; k < 1000; ++k) {
    const auto s = kinematics::control_step(a, data, p, q, target, ToolFrame::kGripper);
    held_seen = held_seen || s.held_joints != 0;
    q += s.qdot * p.period_s;
    for (int i = 0; i < kinematics::kArmJoints; ++i) {
      ASSERT_LE(q[i], a.upper()[i] - p.joint_limit_margin + 1e-9) << "joint " << i << " step " << k;
      ASSERT_GE(q[i], a.lower()[i] + p.joint_limit_margin - 1e-9) << "joint " << i << " step " << k;
    }
  }
  EXPECT_TRUE(held_seen);
}

TEST(ControlStep, NonFiniteInputNeverMovesTheArm) {
  const kinematics::Arm& a = arm(Side::kLeft);
  kinematics::ArmData data;
  JointVector q = JointVector::Zero();
  const Pose target = kinematics::forward(a, data, q, ToolFrame::kGripper);
  q[3] = std::nan("");
  const auto s = kinematics::control_step(a, data, params(), q, target, ToolFrame::kGripper);
  EXPECT_TRUE(s.qdot.isZero());
  EXPECT_FALSE(s.converged);
}

TEST(LimitJointVelocity, KeepsDirectionWithinCapsAndStopsAtTheMargin) {
  const kinematics::ControllerParams& p = params();
  const kinematics::Arm& a = arm(Side::kLeft);
  JointVector q = JointVector::Zero();
  JointVector v;
  v << 3.0, -1.5, 0.5, 0.0, 0.2, 0.1, -6.0;
  const JointVector out = kinematics::limit_joint_velocity(a, p, q, v);
  EXPECT_NEAR(out.normalized().dot(v.normalized()), 1.0, 1e-12);
  EXPECT_LE(out.cwiseAbs().maxCoeff(), p.joint_speed_limit + 1e-12);
  q[0] = a.upper()[0] - p.joint_limit_margin - 0.001;
  JointVector w = JointVector::Zero();
  w[0] = 1.0;
  const JointVector out2 = kinematics::limit_joint_velocity(a, p, q, w);
  EXPECT_NEAR(q[0] + out2[0] * p.period_s, a.upper()[0] - p.joint_limit_margin, 1e-12);
}

TEST(LimitJointVelocity, WithAnAccelerationLimitAJointDrivenAtALimitBrakesAtThatRateAndStopsBeforeIt) {
  const kinematics::ControllerParams& p = params();
  const kinematics::Arm& a = arm(Side::kLeft);
  const double accel = 6.0, dt = p.period_s;
  // Joint 1 at full speed towards its lower limit, asked to keep going; the ramp limits each change.
  JointVector q = JointVector::Zero();
  q[1] = a.lower()[1] + 0.4;
  JointVector v = JointVector::Zero();
  double largest_step = 0.0;
  for (int k = 0; k < 200; ++k) {
    JointVector want = JointVector::Zero();
    want[1] = -p.joint_speed_limit;
    const JointVector ramped = v + (want - v).cwiseMax(-accel * dt).cwiseMin(accel * dt);
    const JointVector out = kinematics::limit_joint_velocity(a, p, q, ramped, accel);
    largest_step = std::max(largest_step, std::abs(out[1] - v[1]));
    v = out;
    q += v * dt;
    ASSERT_GE(q[1], a.lower()[1] + p.joint_limit_margin - 1e-9) << "tick " << k;
  }
  EXPECT_LE(largest_step, accel * dt + 1e-9);
  EXPECT_NEAR(v[1], 0.0, 1e-6);  // stopped at the margin
  // Without it, the clamp one period from the margin steps the speed to what is left at once.
  q[1] = a.lower()[1] + p.joint_limit_margin + 0.002;
  JointVector fast = JointVector::Zero();
  fast[1] = -p.joint_speed_limit;
  EXPECT_GT(std::abs(kinematics::limit_joint_velocity(a, p, q, fast)[1] - fast[1]), accel * dt);
}

}  // namespace
