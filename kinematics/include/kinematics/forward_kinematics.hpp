#pragma once
/// Forward kinematics of one arm: joint angles -> pose of a tool frame in the base frame.

#include "kinematics/arm.hpp"
#include "kinematics/arm_data.hpp"

namespace kinematics {

/// Base -> `frame` pose at joints `q` [rad]; also fills data.joint_rotation/joint_position (or
/// reuses them, when they are already for this arm and q) and returns a reference to data.tool.
/// RT-safe: noexcept, no allocation.
const Pose& forward(const Arm& arm, ArmData& data, const JointVector& q,
                    ToolFrame frame = ToolFrame::kGripper) noexcept;

}  // namespace kinematics
