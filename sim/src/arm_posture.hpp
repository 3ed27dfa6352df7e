#pragma once
// Shared by the simulator's checks and world (not installed): a posture given for the left arm
// as the arm `side` takes it, and the gripper's pose on a wheel's axis.

#include <array>
#include <cmath>

#include <Eigen/Geometry>

#include "kinematics/robot_description.hpp"
#include "kinematics/types.hpp"

namespace sim::detail {

// Baxter's right arm mirrors the left: the joints about (near) vertical axes change sign.
inline kinematics::JointVector posture_for(const std::array<double, 7>& left, kinematics::Side side) {
  kinematics::JointVector q = Eigen::Map<const kinematics::JointVector>(left.data());
  if (side == kinematics::Side::kRight) {
    for (int i = 0; i < 7; i += 2) q[i] = -q[i];
  }
  return q;
}

// The gripper on the wheel axis, `along` out of the wheel's mid-plane (negative: in), z into the
// wheel, its fingers (y) at `roll` about the axis in the valve frame.
inline Eigen::Isometry3d gripper_on_axis(const Eigen::Isometry3d& T_base_valve, double along, double roll) {
  const Eigen::Vector3d n = T_base_valve.linear().col(2);
  const Eigen::Vector3d zg = -n;
  const Eigen::Vector3d yg = T_base_valve.linear() * Eigen::Vector3d(std::cos(roll), std::sin(roll), 0.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = yg.cross(zg);
  T.linear().col(1) = yg;
  T.linear().col(2) = zg;
  T.translation() = T_base_valve.translation() + along * n;
  return T;
}

}  // namespace sim::detail
