#pragma once
/// The orientation error of eq. (8) (Siciliano et al. 2010, sec. 3.7.3).

#include <Eigen/Geometry>

namespace kinematics {

/// eq. (8): e_o = Q_s Q_vd - Q_sd Q_v - S(Q_vd) Q_v, the vector part of Q_d * Q^-1, in the base
/// frame; |e_o| = sin(angle/2). Q_d is first flipped into Q's hemisphere (Q_d and -Q_d are the
/// same rotation), so the error always points along the shorter way round. RT-safe.
Eigen::Vector3d quaternion_error(const Eigen::Quaterniond& current,
                                 const Eigen::Quaterniond& desired) noexcept;

/// Angle of the rotation from `current` to `desired`, in [0, pi] [rad]. RT-safe.
double rotation_angle(const Eigen::Quaterniond& current, const Eigen::Quaterniond& desired) noexcept;

}  // namespace kinematics
