#pragma once
/// kinematics::ArmData: the workspace of one arm, sized at compile time. The free functions
/// fill it; read its members after a call for the intermediate frames. One per thread.

#include <array>

#include "kinematics/types.hpp"

namespace kinematics {

struct ArmData {
  /// Orientation and origin of joint i's frame (after its rotation q_i) in the base frame.
  std::array<Eigen::Matrix3d, kArmJoints> joint_rotation;
  std::array<Eigen::Vector3d, kArmJoints> joint_position;
  /// Base -> tool pose of the last forward() or jacobian() call.
  Pose tool = Pose::Identity();
  /// The last jacobian() result.
  Jacobian jacobian = Jacobian::Zero();
};

}  // namespace kinematics
