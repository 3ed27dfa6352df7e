#pragma once
/// kinematics::ArmData: the workspace of one arm, sized at compile time. The free functions
/// fill it; read its members after a call for the intermediate frames. One per thread.

#include <array>
#include <cstdint>

#include "kinematics/types.hpp"

namespace kinematics {

struct ArmData {
  /// Orientation and origin of joint i's frame (after its rotation q_i) in the base frame.
  std::array<Eigen::Matrix3d, kArmJoints> joint_rotation;
  std::array<Eigen::Vector3d, kArmJoints> joint_position;
  /// Which arm (Arm::id()) and joints the frames above are for. forward() and jacobian() reuse
  /// them when called again with the same arm and the same q bit for bit, so a control tick that
  /// asks for several tool frames and a Jacobian at one q runs the chain (7 sin/cos) once. Only
  /// those functions should write the frames; chain_arm = 0 forces a recomputation.
  std::uint64_t chain_arm = 0;
  JointVector chain_q = JointVector::Zero();
  /// Base -> tool pose of the last forward() or jacobian() call.
  Pose tool = Pose::Identity();
  /// The last jacobian() result.
  Jacobian jacobian = Jacobian::Zero();
};

}  // namespace kinematics
