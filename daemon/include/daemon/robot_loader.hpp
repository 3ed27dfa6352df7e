#pragma once
/// Loads the robot description (etc/robot/baxter.yaml). Throws ConfigError with file, line, key.

#include <string>

#include "kinematics/robot_description.hpp"

namespace valved {

kinematics::RobotDescription load_robot_description(const std::string& path);

}  // namespace valved
