#pragma once
/// The geometric Jacobian of one arm, in the base frame, for a chosen tool frame's origin.

#include "kinematics/arm.hpp"
#include "kinematics/arm_data.hpp"

namespace kinematics {

/// J(q) with [v; w] = J qdot: v the velocity of the tool frame's origin, w the angular velocity,
/// both in the base frame. Runs forward() first (data.tool is the tool pose on return) and
/// returns a reference to data.jacobian. RT-safe: noexcept, no allocation.
const Jacobian& jacobian(const Arm& arm, ArmData& data, const JointVector& q,
                         ToolFrame frame = ToolFrame::kGripper) noexcept;

/// Manipulability w(q) = sqrt(det(J J^T)) (Yoshikawa), used for eq. (12)'s damping; 0 at a
/// singularity. RT-safe.
double manipulability(const Jacobian& j) noexcept;

}  // namespace kinematics
