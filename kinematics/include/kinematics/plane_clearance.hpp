#pragma once
/// How far in front of a plane an arm's hand stays: the wrist (w1) to the gripper endpoint, the
/// last link of kinematics::CentreLine, against the plane through `point` with unit normal
/// `normal` (its front side). The planner keeps a joint-space move in front of a wheel's plane,
/// where the wheels beside it stand: a wrist flipped on the way swept the fingers through them.
/// RT-safe: no allocation.

#include <Eigen/Core>

#include "kinematics/arm.hpp"
#include "kinematics/arm_data.hpp"
#include "kinematics/types.hpp"

namespace kinematics {

/// The least signed distance of the hand (w1 -> gripper endpoint) to the plane at q [m].
double hand_plane_distance(const Arm& arm, ArmData& data, const JointVector& q, const Eigen::Vector3d& point,
                           const Eigen::Vector3d& normal) noexcept;

/// Whether the straight joint-space path from `from` to `to`, sampled every `step_rad` of the
/// joint that moves most, keeps the hand `keep_out_m` in front of the plane, or, starting
/// nearer than that, never comes nearer than it starts (to within a millimetre).
bool joint_path_keeps_in_front(const Arm& arm, ArmData& data, const JointVector& from, const JointVector& to,
                               const Eigen::Vector3d& point, const Eigen::Vector3d& normal, double keep_out_m,
                               double step_rad = 0.05) noexcept;

}  // namespace kinematics
