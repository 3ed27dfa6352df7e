#pragma once
/// Loads the robot description (etc/robot/baxter.yaml). Throws ConfigError with file, line, key.

#include <string>

#include "daemon/config/config.hpp"
#include "kinematics/robot_description.hpp"

namespace valved {

kinematics::RobotDescription load_robot_description(const std::string& path);

/// The robot the daemon runs: config.robot.model with the config's calibrated hand-camera
/// mounts (hand_camera.left / .right) in place of the model's hand_to_camera.
kinematics::RobotDescription load_robot(const Config& config);

}  // namespace valved
