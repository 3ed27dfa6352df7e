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

/// The least distance between `arm`'s centre line and `other` along the straight joint-space path
/// from `from` to `to`, sampled every `step_rad` of the joint that moves most (and at both ends).
double joint_path_clearance(const Arm& arm, ArmData& data, const JointVector& from, const JointVector& to,
                            const CentreLine& other, double step_rad = 0.05) noexcept;

}  // namespace kinematics
