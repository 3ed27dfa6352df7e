#include "kinematics/quaternion_error.hpp"

#include <algorithm>
#include <cmath>

namespace kinematics {

Eigen::Vector3d quaternion_error(const Eigen::Quaterniond& current,
                                 const Eigen::Quaterniond& desired) noexcept {
  // Q_d and -Q_d are one rotation; take the one in Q's hemisphere so e_o turns the short way.
  const double sign = current.dot(desired) < 0.0 ? -1.0 : 1.0;
  const double s_d = sign * desired.w();
  const Eigen::Vector3d v_d = sign * desired.vec();
  // eq. (8): e_o = Q_s Q_vd - Q_sd Q_v - S(Q_vd) Q_v.
  return current.w() * v_d - s_d * current.vec() - v_d.cross(current.vec());
}

double rotation_angle(const Eigen::Quaterniond& current, const Eigen::Quaterniond& desired) noexcept {
  // Scalar part of Q_d Q^-1 is Q . Q_d; atan2 keeps precision near 0 where acos would not.
  const double c = std::abs(current.dot(desired));
  const double s = quaternion_error(current, desired).norm();
  return 2.0 * std::atan2(s, c);
}

}  // namespace kinematics
