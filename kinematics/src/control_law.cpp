#include "kinematics/control_law.hpp"

#include <algorithm>
#include <cmath>

#include "kinematics/jacobian.hpp"
#include "kinematics/quaternion_error.hpp"

namespace kinematics {

namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

// Velocity bounds that keep each joint inside [lower + margin, upper - margin] over one period.
// A joint already outside that band may stand still or move back, never further out.
void position_bounds(const Arm& arm, const ControllerParams& p, const JointVector& q, JointVector& lo,
                     JointVector& hi) noexcept {
  const double dt = p.period_s > 0.0 ? p.period_s : 1e-3;
  for (int i = 0; i < kArmJoints; ++i) {
    hi[i] = std::max(0.0, (arm.upper()[i] - p.joint_limit_margin - q[i]) / dt);
    lo[i] = std::min(0.0, (arm.lower()[i] + p.joint_limit_margin - q[i]) / dt);
  }
}

// Largest s <= 1 with |s qdot_i| <= cap_i for all i: scaling keeps the direction.
double velocity_scale(const JointVector& qdot, const JointVector& caps) noexcept {
  double s = 1.0;
  for (int i = 0; i < kArmJoints; ++i) {
    const double a = std::abs(qdot[i]);
    if (a > caps[i]) s = std::min(s, caps[i] / a);
  }
  return s;
}

// The regulation's speed floors (ControllerParams::min_speed_m_s, min_angular_speed_rad_s). Each
// part of K e slower than its floor is stretched to it, direction kept; inside the tolerance the
// floor falls linearly to zero, so the command stays continuous as the pose converges. A part's
// floor fades out while the other part is far from its own tail (over one tail's width), so a
// target out of reach is still approached by eq. (11) alone and the arm comes to rest.
void raise_to_floor(Twist& v, const ControlStep& s, const ControllerParams& p) noexcept {
  if (!(p.min_speed_m_s > 0.0) && !(p.min_angular_speed_rad_s > 0.0)) return;
  const double tail_p = p.min_speed_m_s / p.kp;                  // |e_p| where kp |e_p| = floor
  const double tail_o = 2.0 * p.min_angular_speed_rad_s / p.ko;  // theta where ko sin(theta/2) ~ floor
  auto fade = [](double e, double tail) { return tail > 0.0 ? std::clamp(2.0 - e / tail, 0.0, 1.0) : 1.0; };
  auto stretch = [](Eigen::Ref<Eigen::Vector3d> part, double error, double tolerance, double floor) {
    const double speed = part.norm();
    const double want = floor * std::min(1.0, error / tolerance);
    if (speed > 0.0 && speed < want) part *= want / speed;
  };
  stretch(v.head<3>(), s.position_error_m, p.position_tolerance_m,
          p.min_speed_m_s * fade(s.orientation_error_rad, tail_o));
  stretch(v.tail<3>(), s.orientation_error_rad, p.orientation_tolerance_rad,
          p.min_angular_speed_rad_s * fade(s.position_error_m, tail_p));
}

// Manipulability from an already factored J J^T (see manipulability()).
double manipulability_of(const Eigen::LLT<Matrix6d>& llt) noexcept {
  if (llt.info() != Eigen::Success) return 0.0;
  return llt.matrixLLT().diagonal().prod();
}

}  // namespace

JointVector joint_limit_gradient(const Arm& arm, const JointVector& q) noexcept {
  // eq. (13), component-wise: mu_i = -(1/n) (q_i - qbar_i) / (q_iM - q_im)^2.
  const JointVector range = arm.upper() - arm.lower();
  return -(q - arm.middle()).cwiseQuotient(range.cwiseProduct(range)) / static_cast<double>(kArmJoints);
}

double damping_factor(double error_norm, double w, const ControllerParams& p) noexcept {
  // eq. (12): lambda = |e| / w(q), kept within [damping_min, damping_max] (see the header).
  if (!(w > 0.0)) return p.damping_max;
  const double lambda = error_norm / w;
  if (!(lambda == lambda)) return p.damping_max;
  return std::clamp(lambda, p.damping_min, p.damping_max);
}

JointVector velocity_caps(const Arm& arm, const ControllerParams& p) noexcept {
  return arm.velocity_limit().cwiseMin(JointVector::Constant(p.joint_speed_limit));
}

JointVector limit_joint_velocity(const Arm& arm, const ControllerParams& p, const JointVector& q,
                                 const JointVector& qdot, double accel_limit) noexcept {
  if (!q.allFinite() || !qdot.allFinite()) return JointVector::Zero();
  JointVector lo, hi;
  position_bounds(arm, p, q, lo, hi);
  if (accel_limit > 0.0) {
    // Room d to the margin: v^2 / (2 a) + v dt <= d holds the ramp's stop at a a tick, a whole
    // period at v included (the position clamp's own d / dt near the end). Along the way the
    // bound falls by at most a dt a tick, so the ramp can follow it down.
    const double dt = p.period_s > 0.0 ? p.period_s : 1e-3;
    const double h = accel_limit * dt;
    auto room = [&](double d) { return d > 0.0 ? std::sqrt(h * h + 2.0 * accel_limit * d) - h : 0.0; };
    for (int i = 0; i < kArmJoints; ++i) {
      hi[i] = std::min(hi[i], room(arm.upper()[i] - p.joint_limit_margin - q[i]));
      lo[i] = std::max(lo[i], -room(q[i] - arm.lower()[i] - p.joint_limit_margin));
    }
  }
  JointVector out = qdot.cwiseMax(lo).cwiseMin(hi);
  return out * velocity_scale(out, velocity_caps(arm, p));
}

ControlStep control_step(const Arm& arm, ArmData& data, const ControllerParams& p, const JointVector& q,
                         const Pose& target, ToolFrame frame) noexcept {
  return control_step(arm, data, p, q, target, frame, Twist::Zero());
}

ControlStep control_step(const Arm& arm, ArmData& data, const ControllerParams& p, const JointVector& q,
                         const Pose& target, ToolFrame frame, const Twist& feedforward) noexcept {
  ControlStep s;
  if (!q.allFinite() || !target.matrix().allFinite() || !feedforward.allFinite()) {
    s.position_error_m = s.orientation_error_rad = std::nan("");
    return s;  // qdot stays zero: a bad input never moves the arm
  }
  const Jacobian& j = jacobian(arm, data, q, frame);
  const Pose& tool = data.tool;

  // eqs. (7), (8).
  const Eigen::Vector3d e_p = target.translation() - tool.translation();
  const Eigen::Quaterniond q_now(tool.linear());
  Eigen::Quaterniond q_des(target.linear());
  q_des.normalize();
  const Eigen::Vector3d e_o = quaternion_error(q_now, q_des);
  s.error << e_p, e_o;
  s.position_error_m = e_p.norm();
  s.orientation_error_rad = rotation_angle(q_now, q_des);
  s.converged =
      s.position_error_m < p.position_tolerance_m && s.orientation_error_rad < p.orientation_tolerance_rad;

  // eq. (11): the task velocity K e (with the tail's floors), plus the reference's own motion.
  Twist v;
  v << p.kp * e_p, p.ko * e_o;
  raise_to_floor(v, s, p);
  v += feedforward;
  const JointVector mu = p.kj * joint_limit_gradient(arm, q);

  // eq. (12): J* = J^T (J J^T + lambda^2 I)^-1 with lambda from w(q) = sqrt(det(J J^T)).
  Matrix6d jjt;
  jjt.noalias() = j * j.transpose();
  Eigen::LLT<Matrix6d> llt(jjt);
  s.manipulability = manipulability_of(llt);
  const double error_norm = s.error.norm();
  s.damping = damping_factor(error_norm, s.manipulability, p);
  Matrix6d a = jjt;
  a.diagonal().array() += s.damping * s.damping;
  llt.compute(a);

  // eq. (11): u = J* K e.
  s.u.noalias() = j.transpose() * llt.solve(v);
  // eq. (14): u_opt = (I - J# J) kj mu, with the projector's own damping damping_min (see the
  // header): I - J^T (J J^T + d^2 I)^-1 J = d^2 (J^T J + d^2 I)^-1 is bounded for any d > 0.
  // Near the target lambda is clamped to damping_min: the same matrix, already factored.
  Twist j_mu;
  j_mu.noalias() = j * mu;
  s.u_opt = mu;
  if (s.damping == p.damping_min) {
    s.u_opt.noalias() -= j.transpose() * llt.solve(j_mu);
  } else {
    a = jjt;
    a.diagonal().array() += p.damping_min * p.damping_min;
    const Eigen::LLT<Matrix6d> llt_null(a);
    s.u_opt.noalias() -= j.transpose() * llt_null.solve(j_mu);
  }
  JointVector qdot = s.u + s.u_opt;

  // Position limits: hold each joint that would cross one at the velocity that reaches it and
  // re-solve the task with the others (saturation in the null space). At most n rounds.
  JointVector lo, hi;
  position_bounds(arm, p, q, lo, hi);
  JointVector q_held = JointVector::Zero();
  std::uint8_t held = 0;
  for (int round = 0; round < kArmJoints; ++round) {
    bool changed = false;
    for (int i = 0; i < kArmJoints; ++i) {
      if ((held >> i) & 1u) continue;
      if (qdot[i] > hi[i] || qdot[i] < lo[i]) {
        q_held[i] = std::clamp(qdot[i], lo[i], hi[i]);
        held = static_cast<std::uint8_t>(held | (1u << i));
        changed = true;
      }
    }
    if (!changed) break;
    Jacobian j_free = j;
    JointVector mu_free = mu;
    for (int i = 0; i < kArmJoints; ++i) {
      if ((held >> i) & 1u) {
        j_free.col(i).setZero();
        mu_free[i] = 0.0;
      }
    }
    Twist v_free = v;
    v_free.noalias() -= j * q_held;
    Matrix6d a_free;
    a_free.noalias() = j_free * j_free.transpose();
    llt.compute(a_free);
    const double lambda = damping_factor(error_norm, manipulability_of(llt), p);
    a = a_free;
    a.diagonal().array() += lambda * lambda;
    llt.compute(a);
    a_free.diagonal().array() += p.damping_min * p.damping_min;
    const Eigen::LLT<Matrix6d> llt_free_null(a_free);
    j_mu.noalias() = j_free * mu_free;
    qdot = q_held + mu_free;
    qdot.noalias() += j_free.transpose() * llt.solve(v_free);
    qdot.noalias() -= j_free.transpose() * llt_free_null.solve(j_mu);
  }
  s.held_joints = held;

  // Velocity limits, direction kept; the position bounds contain 0, so scaling keeps them.
  s.velocity_scale = velocity_scale(qdot, velocity_caps(arm, p));
  s.qdot = qdot * s.velocity_scale;
  if (!s.qdot.allFinite()) s.qdot.setZero();
  return s;
}

}  // namespace kinematics
