#pragma once
/// The turn of sec. 4: with the gripper inside the wheel, only the last joint (w2) rotates.

#include "kinematics/arm.hpp"
#include "kinematics/controller_params.hpp"
#include "kinematics/direction.hpp"

namespace kinematics {

/// Sense of the turn as seen from the robot looking along the tool's +z (its approach axis,
/// towards the valve), i.e. facing the handwheel as an operator does: clockwise closes a valve.

/// The last joint's goal for a turn.
struct TurnPlan {
  double start_rad = 0.0;   ///< w2 at the start
  double target_rad = 0.0;  ///< w2 goal, within limits minus the margin
  double angle_rad = 0.0;   ///< |target - start|: the turn actually possible
  bool complete = true;     ///< false when the limits cut the requested angle short
};

/// +1 when a positive turn of w2 is a positive rotation about `frame`'s z, else -1. RT-safe.
double last_joint_sense(const Arm& arm, ToolFrame frame = ToolFrame::kHand) noexcept;

/// Plans a turn of `angle_rad` >= 0 in `direction` from joints q. Clockwise about the tool's +z
/// is a positive rotation about it; the sign of w2's axis in the tool frame maps it to w2. RT-safe.
TurnPlan plan_turn(const Arm& arm, const ControllerParams& params, const JointVector& q, double angle_rad,
                   Direction direction) noexcept;

/// qdot for one period of the turn: zero on joints 0-5, w2 towards plan.target_rad at up to
/// speed_rad_s (and the velocity caps), never overshooting within the period, and slowing near
/// the target so that braking at brake_rad_s2 stops it there: a command whose acceleration is
/// limited downstream cannot stop a deadbeat law in time, and circles the target. RT-safe.
JointVector turn_step(const Arm& arm, const ControllerParams& params, const JointVector& q,
                      const TurnPlan& plan, double speed_rad_s, double brake_rad_s2) noexcept;

/// True when w2 is within tolerance_rad of the plan's target. RT-safe.
bool turn_done(const JointVector& q, const TurnPlan& plan, double tolerance_rad = 1e-3) noexcept;

}  // namespace kinematics
