#include "kinematics/forward_kinematics.hpp"

#include <cmath>
#include <cstring>

#include "kinematics/jacobian.hpp"

namespace kinematics {

namespace {

// R <- R * Rot(axis, angle). The z case touches two columns only: the Baxter fast path.
inline void rotate(const Arm& arm, int i, double angle, Eigen::Matrix3d& r) noexcept {
  if (arm.joint_axis_is_z(i)) {
    const double c = std::cos(angle);
    const double s = std::sin(angle);
    const Eigen::Vector3d c0 = r.col(0);
    const Eigen::Vector3d c1 = r.col(1);
    r.col(0) = c * c0 + s * c1;
    r.col(1) = c * c1 - s * c0;
  } else {
    r = r * Eigen::AngleAxisd(angle, arm.joint_axis(i)).toRotationMatrix();
  }
}

}  // namespace

const Pose& forward(const Arm& arm, ArmData& data, const JointVector& q, ToolFrame frame) noexcept {
  // The joint frames depend on q only: a second call at the same q (another tool frame, the
  // Jacobian) reuses them. Compared bit for bit, so the result is what recomputing would give.
  if (data.chain_arm != arm.id() ||
      std::memcmp(data.chain_q.data(), q.data(), sizeof(double) * kArmJoints) != 0) {
    // URDF chain: T_i = T_{i-1} * origin_i * Rot(axis_i, q_i), with the mount folded into origin_0.
    Eigen::Matrix3d r = arm.joint_origin(0).linear();
    Eigen::Vector3d p = arm.joint_origin(0).translation();
    rotate(arm, 0, q[0], r);
    data.joint_rotation[0] = r;
    data.joint_position[0] = p;
    for (int i = 1; i < kArmJoints; ++i) {
      const Pose& o = arm.joint_origin(i);
      p.noalias() += r * o.translation();
      r = r * o.linear();
      rotate(arm, i, q[i], r);
      data.joint_rotation[i] = r;
      data.joint_position[i] = p;
    }
    data.chain_arm = arm.id();
    data.chain_q = q;
  }
  const Eigen::Matrix3d& r = data.joint_rotation[kArmJoints - 1];
  const Eigen::Vector3d& p = data.joint_position[kArmJoints - 1];
  const Pose& tool = arm.wrist_to_tool(frame);
  data.tool.translation() = p + r * tool.translation();
  data.tool.linear() = r * tool.linear();
  return data.tool;
}

const Jacobian& jacobian(const Arm& arm, ArmData& data, const JointVector& q, ToolFrame frame) noexcept {
  forward(arm, data, q, frame);
  const Eigen::Vector3d p_tool = data.tool.translation();
  for (int i = 0; i < kArmJoints; ++i) {
    // Revolute joint: v = z_i x (p - o_i), w = z_i, all in the base frame.
    const Eigen::Vector3d z = arm.joint_axis_is_z(i)
                                  ? Eigen::Vector3d(data.joint_rotation[i].col(2))
                                  : Eigen::Vector3d(data.joint_rotation[i] * arm.joint_axis(i));
    data.jacobian.block<3, 1>(0, i) = z.cross(p_tool - data.joint_position[i]);
    data.jacobian.block<3, 1>(3, i) = z;
  }
  return data.jacobian;
}

double manipulability(const Jacobian& j) noexcept {
  Eigen::Matrix<double, 6, 6> a;
  a.noalias() = j * j.transpose();
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(a);
  if (llt.info() != Eigen::Success) return 0.0;
  // det(A) = prod(L_ii)^2, so sqrt(det A) = prod(L_ii).
  return llt.matrixLLT().diagonal().prod();
}

}  // namespace kinematics
