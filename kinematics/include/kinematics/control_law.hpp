#pragma once
/// The kinematic pose controller of sec. 5.2, one call per control period:
///
///   qdot = J* K e + (I - J* J) kj mu                                          eq. (15)
///   e = [p_d - p; e_o]  (eqs. (7), (8)),  K = diag(kp I3, ko I3)              eq. (11)
///   J* = J^T (J J^T + lambda^2 I6)^-1                                         eq. (12)
///   lambda = clamp(|e| / w(q), damping_min, damping_max),  w = sqrt(det(J J^T))
///   mu_i = -(1/n) (q_i - qbar_i) / (q_iM - q_im)^2                            eq. (13)
///
/// Why lambda is clamped: the paper's |e|/w(q) grows without bound as w -> 0, which at a
/// singularity divides by zero and, just before it, damps J* to nothing so the arm can never
/// leave the singular posture; damping_max caps it, keeping qdot finite and continuous there.
/// Far from the target |e| is large and the raw ratio would damp (slow) every direction even
/// with a well-conditioned J; the cap bounds that slow-down too. damping_min keeps
/// J J^T + lambda^2 I positive definite (conditioned by (s_max^2 + d_min^2) / d_min^2) as
/// |e| -> 0 near a singular posture, where the raw ratio would let lambda vanish.
///
/// Why mu is a vector: eq. (13) as printed sums over i and so is a scalar, the shape of the
/// functional rather than of its gradient, and without the square that functional would need.
/// We use the gradient of Siciliano's distance-from-mid-range functional
///   w(q) = -1/(2n) sum_i ((q_i - qbar_i) / (q_iM - q_im))^2,
/// whose i-th component is the printed summand: mu = grad w, with
///   mu_i = -(1/n) (q_i - qbar_i) / (q_iM - q_im)^2.
/// Projected through (I - J# J) it moves the joints towards mid-range without disturbing the
/// tool.
///
/// Why the projector has its own damping: with the task's J* the projection leaks into the task
/// space, J (I - J* J) mu = lambda^2 (J J^T + lambda^2 I)^-1 J mu, and with kj = 20 that leak
/// balances K e centimetres from the target (measured: 496 of 500 random targets stalled at
/// 2-5 cm). J# uses damping_min instead: I - J#J = d^2 (J^T J + d^2 I)^-1 stays bounded in
/// [0, I] at any singularity and leaks at most d/2 per unit of mu.
///
/// Limits, beyond the paper: a joint whose qdot would carry it past its position limit (minus
/// joint_limit_margin) within the next period is held at the velocity that just reaches it, and
/// the task is re-solved with the remaining joints (saturation in the null space, Flacco et al.
/// 2012), so a limit costs the redundancy before it costs the task. The result is then scaled,
/// direction kept, so no |qdot_i| exceeds min(URDF velocity_i, joint_speed_limit).

#include <cstdint>

#include "kinematics/arm.hpp"
#include "kinematics/arm_data.hpp"
#include "kinematics/controller_params.hpp"

namespace kinematics {

/// The outcome of one control step; every field is for logging and decisions, qdot is the command.
struct ControlStep {
  JointVector qdot = JointVector::Zero();   ///< command to send, eq. (15) after limits [rad/s]
  JointVector u = JointVector::Zero();      ///< task term J* K e of eq. (11), before limits [rad/s]
  JointVector u_opt = JointVector::Zero();  ///< null-space term of eq. (14), before limits [rad/s]
  Twist error = Twist::Zero();              ///< e = [e_p; e_o] of eqs. (7), (8), base frame
  double position_error_m = 0.0;            ///< |e_p|
  double orientation_error_rad = 0.0;       ///< angle of the rotation current -> desired
  double manipulability = 0.0;              ///< w(q)
  double damping = 0.0;                     ///< lambda used in eq. (12)
  double velocity_scale = 1.0;              ///< factor applied for the velocity limits, (0, 1]
  std::uint8_t held_joints = 0;             ///< bit i: joint i held at a position limit
  bool converged = false;                   ///< both errors within the configured tolerances
};

/// One step of eq. (15) driving `frame` to `target` (base -> desired tool pose) from joints q.
/// `feedforward` is the reference's own twist [m/s; rad/s] (zero for the paper's regulation),
/// added to K e so a moving reference (LineReference) is tracked without lag.
/// RT-safe: noexcept, no allocation; uses data as scratch (data.tool and data.jacobian at q).
[[nodiscard]] ControlStep control_step(const Arm& arm, ArmData& data, const ControllerParams& params,
                                       const JointVector& q, const Pose& target, ToolFrame frame,
                                       const Twist& feedforward) noexcept;
/// As above, regulating to a fixed target (zero feedforward).
[[nodiscard]] ControlStep control_step(const Arm& arm, ArmData& data, const ControllerParams& params,
                                       const JointVector& q, const Pose& target,
                                       ToolFrame frame = ToolFrame::kGripper) noexcept;

/// eq. (13), as a vector (see above): the gradient of the distance-from-mid-range functional.
/// RT-safe.
JointVector joint_limit_gradient(const Arm& arm, const JointVector& q) noexcept;

/// lambda of eq. (12): |e| / w clamped to [damping_min, damping_max]; damping_max when w = 0.
/// RT-safe.
double damping_factor(double error_norm, double manipulability, const ControllerParams& params) noexcept;

/// Makes any joint velocity safe to send: each joint clamped so it stays within its position
/// limits (minus the margin) over the next period, then the vector scaled, direction kept, to
/// the velocity limits. Joints already outside the margin may only move back inwards.
/// `accel_limit` > 0 [rad/s^2]: a joint also never goes faster towards a limit than it can stop
/// in before it, decelerating at that limit, so the clamp does not step the speed down near a
/// limit faster than the ramp may. RT-safe.
JointVector limit_joint_velocity(const Arm& arm, const ControllerParams& params, const JointVector& q,
                                 const JointVector& qdot, double accel_limit = 0.0) noexcept;

/// Per-joint velocity cap: min(URDF velocity_i, joint_speed_limit) [rad/s]. RT-safe.
JointVector velocity_caps(const Arm& arm, const ControllerParams& params) noexcept;

}  // namespace kinematics
