#pragma once
/// The robot as its description file gives it (etc/robot/baxter.yaml): plain data, URDF
/// conventions, loaded once by the daemon. kinematics::Arm is built from it; the simulator builds
/// its "true" robot from a perturbed copy.

#include <array>
#include <string>

#include <Eigen/Core>

namespace kinematics {

/// A fixed URDF origin: T = Trans(xyz) * Rz(yaw) Ry(pitch) Rx(roll), rpy = (roll, pitch, yaw).
struct Origin {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();  ///< [rad]
};

/// A revolute joint: T_parent_child(q) = origin * Rot(axis, q).
struct JointDescription {
  std::string name;
  Origin origin;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit vector in the child frame
  double lower = 0.0;                               ///< position limit [rad]
  double upper = 0.0;                               ///< position limit [rad]
  double velocity = 0.0;                            ///< velocity limit [rad/s]
  double effort = 0.0;                              ///< effort limit [N*m]
};

inline constexpr int kArmJoints = 7;

enum class Side { kLeft = 0, kRight = 1 };

struct ArmDescription {
  Side side = Side::kLeft;
  Origin mount;                                     ///< base -> arm mount
  std::array<JointDescription, kArmJoints> joints;  ///< s0 s1 e0 e1 w0 w1 w2
  Origin wrist_to_hand;                             ///< last joint's child -> hand
  Origin hand_to_camera;                            ///< hand -> hand camera optical frame
  Origin hand_to_gripper;                           ///< hand -> gripper endpoint (between the fingertips)
};

struct HeadDescription {
  JointDescription pan;   ///< base -> head, about z
  Origin head_to_camera;  ///< head -> head camera optical frame
};

struct RobotDescription {
  std::array<ArmDescription, 2> arms;  ///< indexed by Side
  HeadDescription head;
  double finger_thickness = 0.012;           ///< [m] (paper sec. 5.1)
  double finger_width = 0.01725;             ///< [m] fingertip offset from the gripper axis
  std::array<double, kArmJoints> neutral{};  ///< a comfortable start posture [rad]

  const ArmDescription& arm(Side s) const { return arms[static_cast<int>(s)]; }
};

}  // namespace kinematics
