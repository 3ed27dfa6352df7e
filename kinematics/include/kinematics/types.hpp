#pragma once
/// The fixed-size types of the kinematics module. Everything the control cycle touches has a
/// compile-time size, so nothing in it allocates.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "kinematics/robot_description.hpp"

namespace kinematics {

/// Joint positions [rad] or velocities [rad/s] of one arm, ordered s0 s1 e0 e1 w0 w1 w2.
using JointVector = Eigen::Matrix<double, kArmJoints, 1>;
/// Geometric Jacobian in the base frame: rows vx vy vz wx wy wz, one column per joint.
using Jacobian = Eigen::Matrix<double, 6, kArmJoints>;
/// A spatial velocity or pose error in the base frame: [linear (m, m/s); angular (rad, rad/s)].
using Twist = Eigen::Matrix<double, 6, 1>;
/// A rigid transform; `Pose T_a_b` maps coordinates in frame b to frame a.
using Pose = Eigen::Isometry3d;

/// The frames of the hand a pose can be asked for.
enum class ToolFrame {
  kWrist = 0,    ///< the last joint's child link (URDF "wrist")
  kHand = 1,     ///< URDF "hand": the paper's end-effector frame F_e
  kGripper = 2,  ///< gripper endpoint, between the fingertips
  kCamera = 3,   ///< hand camera optical frame F_c (z along the view, x right, y down)
};
inline constexpr int kToolFrames = 4;

/// A URDF origin as a transform: Trans(xyz) * Rz(yaw) Ry(pitch) Rx(roll).
Pose to_pose(const Origin& origin) noexcept;

}  // namespace kinematics
