#pragma once
/// Loads a simulator scene (etc/scenes/*.yaml) into a sim::Scene. Every failure throws
/// ConfigError with file, line and key: YAML errors, unknown keys, non-finite numbers, values
/// out of range, unknown valve names, and every problem sim::check_scene() finds against the
/// robot (overlapping wheels, LEDs off their wheel, valves out of reach of both arms, ...).
/// The format is documented in etc/scenes/paper.yaml.

#include <string>

#include "kinematics/robot_description.hpp"
#include "sim/scene.hpp"

namespace valved {

sim::Scene load_scene(const std::string& path, const kinematics::RobotDescription& robot);

}  // namespace valved
