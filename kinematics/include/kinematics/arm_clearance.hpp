#pragma once
/// How close two arms come: each arm as its centre line, the axes of its links from the shoulder
/// (s1) through the elbow (e1) and the wrist (w1) to the gripper endpoint. The links are capsules
/// about those lines, so two arms touch when their lines come closer than the two radii.
/// Used by the planner to keep a joint-space move clear of the idle arm, and by the simulator to
/// tell when the arms touch. RT-safe: no allocation.

#include <array>

#include <Eigen/Core>

#include "kinematics/arm.hpp"
#include "kinematics/arm_data.hpp"
#include "kinematics/types.hpp"

namespace kinematics {

/// s1, e1, w1, gripper endpoint, in the base frame.
using CentreLine = std::array<Eigen::Vector3d, 4>;

/// The centre line of `arm` at `q` (runs forward kinematics into `data`).
CentreLine centre_line(const Arm& arm, ArmData& data, const JointVector& q) noexcept;

/// The least distance between segments [p1, q1] and [p2, q2].
double segment_distance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                        const Eigen::Vector3d& q2) noexcept;

/// The least distance between two centre lines.
double centre_line_distance(const CentreLine& a, const CentreLine& b) noexcept;

/// Whether a move out along the gripper's axis (a planned move's retreat, the return's back-off)
/// closes on the other arm: the arms `apart_m` now, nearer than `near_m` and 5 mm (beyond a
/// reading's noise) nearer than the `apart_at_start_m` the move began at. An arm working across
/// backs its wrist towards the other's shoulder that way, and has no room left to go on.
constexpr bool closing_on(double apart_m, double apart_at_start_m, double near_m) noexcept {
  return apart_m < near_m && apart_m < apart_at_start_m - 0.005;
}

/// The least distance between `arm`'s centre line and `other` along the straight joint-space path
/// from `from` to `to`, sampled every `step_rad` of the joint that moves most (and at both ends).
double joint_path_clearance(const Arm& arm, ArmData& data, const JointVector& from, const JointVector& to,
                            const CentreLine& other, double step_rad = 0.05) noexcept;

/// Whether that path keeps `keep_out_m` from `other` or, starting nearer than that, never comes
/// nearer than it starts (to within a millimetre): the way out of a tight spot is allowed.
bool joint_path_keeps_clear(const Arm& arm, ArmData& data, const JointVector& from, const JointVector& to,
                            const CentreLine& other, double keep_out_m, double step_rad = 0.05) noexcept;

}  // namespace kinematics
