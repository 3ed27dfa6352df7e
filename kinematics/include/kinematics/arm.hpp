#pragma once
/// kinematics::Arm: the const model of one 7-joint arm, built once from its description, with
/// every fixed transform precomputed. Read-only after construction, so the control thread and
/// a logger may share one. Pair it with an ArmData workspace and call the free functions of
/// forward_kinematics.hpp, jacobian.hpp and control_law.hpp.

#include <array>
#include <cstdint>

#include "kinematics/robot_description.hpp"
#include "kinematics/types.hpp"

namespace kinematics {

class Arm {
 public:
  /// Precomputes the fixed transforms. Throws std::invalid_argument on a non-unit joint axis or
  /// lower >= upper (the daemon's loader reports those with file and line first).
  explicit Arm(const ArmDescription& description);

  Side side() const noexcept { return side_; }
  /// Non-zero, unique to each constructed model (a copy shares it: it is the same model); keys
  /// the joint frames an ArmData holds.
  std::uint64_t id() const noexcept { return id_; }
  /// Position limits [rad] and velocity limits [rad/s] as the description gives them.
  const JointVector& lower() const noexcept { return lower_; }
  const JointVector& upper() const noexcept { return upper_; }
  const JointVector& velocity_limit() const noexcept { return velocity_; }
  /// Middle of each joint's range, q-bar of eq. (13) [rad].
  const JointVector& middle() const noexcept { return middle_; }

  /// base -> joint i's frame at q_i = 0, i.e. mount * origin_0 for i = 0, origin_i otherwise.
  const Pose& joint_origin(int i) const noexcept { return origin_[i]; }
  /// Joint i's rotation axis, a unit vector in its own frame.
  const Eigen::Vector3d& joint_axis(int i) const noexcept { return axis_[i]; }
  /// True when joint i turns about its frame's z (every Baxter joint): the fast path of FK.
  bool joint_axis_is_z(int i) const noexcept { return axis_is_z_[i]; }
  /// wrist (the last joint's child) -> tool frame.
  const Pose& wrist_to_tool(ToolFrame frame) const noexcept { return tool_[static_cast<int>(frame)]; }

  /// True when every q_i is inside [lower_i, upper_i].
  bool within_limits(const JointVector& q) const noexcept;

 private:
  Side side_;
  std::uint64_t id_;
  std::array<Pose, kArmJoints> origin_;
  std::array<Eigen::Vector3d, kArmJoints> axis_;
  std::array<bool, kArmJoints> axis_is_z_{};
  std::array<Pose, kToolFrames> tool_;
  JointVector lower_, upper_, velocity_, middle_;
};

}  // namespace kinematics
