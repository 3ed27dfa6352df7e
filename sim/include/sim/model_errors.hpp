#pragma once
/// How the simulated ("true") robot differs from the nominal description the controller uses:
/// joint zero offsets, link-length errors and hand-camera mounting errors, drawn per seed. The
/// paper quotes about 5 mm positional accuracy for Baxter (sec. 5.1); the defaults give errors
/// of that order at the gripper.

#include <cstdint>

#include "kinematics/robot_description.hpp"

namespace sim {

struct ModelErrors {
  double joint_offset = 0.0;     ///< sigma of each joint's zero offset [rad]
  double link_length = 0.0;      ///< sigma of each joint origin's translation error, per axis [m]
  double camera_position = 0.0;  ///< sigma of the hand/head camera mount position, per axis [m]
  double camera_rotation = 0.0;  ///< sigma of the camera mount rotation, per axis [rad]
  double head_pan_offset = 0.0;  ///< sigma of the head pan zero offset [rad]

  bool zero() const noexcept {
    return joint_offset == 0.0 && link_length == 0.0 && camera_position == 0.0 && camera_rotation == 0.0 &&
           head_pan_offset == 0.0;
  }
};

/// The true robot: `nominal` with errors drawn from `errors` by `seed`. A joint offset d turns
/// origin into origin * Rot(axis, d), so an encoder reading q means a true angle q + d. Limits
/// stay as read by the encoders. Zero errors return `nominal` unchanged.
kinematics::RobotDescription perturb_description(const kinematics::RobotDescription& nominal,
                                                 const ModelErrors& errors, std::uint64_t seed);

}  // namespace sim
