#pragma once
/// Checks a scene makes physical sense for the robot: wheels that do not overlap, sit on their
/// panels and clear them, LEDs on their wheels, every valve within reach of an arm, a valid
/// schedule, finite numbers. Each problem names the scene key it concerns (the loader turns
/// that into file and line). The checks allow for the randomization ranges, so every trial
/// drawn from a valid scene is valid too.

#include <string>
#include <vector>

#include "kinematics/robot_description.hpp"
#include "sim/scene.hpp"

namespace sim {

struct SceneIssue {
  std::string key;   ///< dotted path as in the file, e.g. "panels[0].valves[2].at"
  std::string what;  ///< what is wrong, with the numbers
};

/// Every problem found (empty: the scene is usable).
std::vector<SceneIssue> check_scene(const Scene& scene, const kinematics::RobotDescription& robot);

/// Reach of an arm for a wheel: the wrist (joint w1) must stand on the wheel axis, in front of
/// it by the w1 -> gripper length, within the shoulder (s1) -> w1 length of the arm. Returns
/// the remaining margin [m] (negative: out of reach), using the nominal geometry at q = 0.
double reach_margin(const kinematics::ArmDescription& arm, const Eigen::Isometry3d& T_base_valve);

/// True when the paper's controller (kinematics::control_step, eq. (15), with the joint limits)
/// brings an arm from its neutral posture to the gripper 20 mm into the wheel along its axis,
/// fingers between two spokes (any of the four such rolls).
bool ik_reaches(const kinematics::RobotDescription& robot, kinematics::Side side, const Valve& valve,
                const Eigen::Isometry3d& T_base_valve);

}  // namespace sim
