#pragma once
// Closed-loop simulation of the control law: q integrates qdot for one period per step, as the
// robot's velocity interface does, and every step is checked against the limits.

#include <algorithm>
#include <cmath>

#include "kinematics/control_law.hpp"
#include "kinematics/forward_kinematics.hpp"

namespace kinematics_test {

struct LoopResult {
  kinematics::JointVector q;
  kinematics::ControlStep last;
  double time_s = 0.0;  ///< time of the first converged step (or the whole run)
  bool converged = false;
  bool position_limit_violated = false;
  bool velocity_limit_violated = false;
  double max_qdot_jump = 0.0;  ///< largest |qdot_k - qdot_{k-1}|_inf [rad/s]
};

inline LoopResult run_loop(const kinematics::Arm& arm, const kinematics::ControllerParams& p,
                           kinematics::JointVector q, const kinematics::Pose& target, double max_time_s,
                           kinematics::ToolFrame frame = kinematics::ToolFrame::kGripper) {
  kinematics::ArmData data;
  LoopResult r;
  const kinematics::JointVector caps = kinematics::velocity_caps(arm, p);
  kinematics::JointVector prev = kinematics::JointVector::Zero();
  const int steps = static_cast<int>(std::ceil(max_time_s / p.period_s));
  for (int k = 0; k < steps; ++k) {
    r.last = kinematics::control_step(arm, data, p, q, target, frame);
    if (r.last.converged) {
      r.converged = true;
      r.time_s = k * p.period_s;
      break;
    }
    const kinematics::JointVector& v = r.last.qdot;
    if (((v.cwiseAbs() - caps).array() > 1e-12).any()) r.velocity_limit_violated = true;
    if (k > 0) r.max_qdot_jump = std::max(r.max_qdot_jump, (v - prev).cwiseAbs().maxCoeff());
    prev = v;
    q += v * p.period_s;
    if (((q - arm.upper()).array() > 1e-12).any() || ((arm.lower() - q).array() > 1e-12).any()) {
      r.position_limit_violated = true;
    }
    r.time_s = (k + 1) * p.period_s;
  }
  r.q = q;
  return r;
}

}  // namespace kinematics_test
