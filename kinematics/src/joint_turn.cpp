#include "kinematics/joint_turn.hpp"

#include <algorithm>
#include <cmath>

#include "kinematics/control_law.hpp"

namespace kinematics {

namespace {
constexpr int kLast = kArmJoints - 1;
}

double last_joint_sense(const Arm& arm, ToolFrame frame) noexcept {
  // w2 turns about its axis, seen from the tool.
  const Eigen::Vector3d axis_in_tool = arm.wrist_to_tool(frame).linear().transpose() * arm.joint_axis(kLast);
  return axis_in_tool.z() < 0.0 ? -1.0 : 1.0;
}

TurnPlan plan_turn(const Arm& arm, const ControllerParams& p, const JointVector& q, double angle_rad,
                   Direction direction) noexcept {
  TurnPlan plan;
  plan.start_rad = q[kLast];
  if (!std::isfinite(angle_rad) || !std::isfinite(q[kLast])) {
    plan.target_rad = std::isfinite(q[kLast]) ? q[kLast] : 0.0;
    plan.angle_rad = 0.0;
    plan.complete = false;
    return plan;
  }
  // Looking along the tool's +z, a clockwise turn is a positive rotation about +z (right-hand
  // rule, thumb pointing away from the viewer).
  const double axis_sign = last_joint_sense(arm, ToolFrame::kHand);
  const double sense = direction == Direction::kClockwise ? 1.0 : -1.0;
  const double wanted = q[kLast] + sense * axis_sign * std::abs(angle_rad);
  const double lo = arm.lower()[kLast] + p.joint_limit_margin;
  const double hi = arm.upper()[kLast] - p.joint_limit_margin;
  plan.target_rad = std::clamp(wanted, std::min(lo, q[kLast]), std::max(hi, q[kLast]));
  plan.angle_rad = std::abs(plan.target_rad - plan.start_rad);
  plan.complete = std::abs(plan.target_rad - wanted) < 1e-12;
  return plan;
}

JointVector turn_step(const Arm& arm, const ControllerParams& p, const JointVector& q, const TurnPlan& plan,
                      double speed_rad_s, double brake_rad_s2) noexcept {
  JointVector qdot = JointVector::Zero();
  if (!q.allFinite() || !std::isfinite(plan.target_rad) || !(p.period_s > 0.0)) return qdot;
  const double e = plan.target_rad - q[kLast];
  double cap = std::max(0.0, std::min(speed_rad_s, velocity_caps(arm, p)[kLast]));
  // v^2 = 2 a |e|: the speed from which braking at a stops on the target.
  if (brake_rad_s2 > 0.0) cap = std::min(cap, std::sqrt(2.0 * brake_rad_s2 * std::abs(e)));
  // Reach the target exactly at the end of the period rather than overshoot it.
  qdot[kLast] = std::clamp(e / p.period_s, -cap, cap);
  return limit_joint_velocity(arm, p, q, qdot);
}

bool turn_done(const JointVector& q, const TurnPlan& plan, double tolerance_rad) noexcept {
  return std::abs(q[kLast] - plan.target_rad) <= tolerance_rad;
}

}  // namespace kinematics
