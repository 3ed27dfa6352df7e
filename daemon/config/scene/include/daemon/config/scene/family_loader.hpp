#pragma once
/// Loads a scene family (etc/scenes/families/*.yaml) into a sim::SceneFamily: a base scene (a
/// scene file, relative to the family file) and the ranges each trial's scene is drawn from.
/// Every failure throws ConfigError with file, line and key: unknown keys, ranges with lo > hi
/// or outside what the simulator supports, unknown LED colours, a base scene that does not load.
/// The format is documented in etc/scenes/families/plant.yaml.

#include <string>

#include "kinematics/robot_description.hpp"
#include "sim/scene_family.hpp"

namespace valved {

sim::SceneFamily load_family(const std::string& path, const kinematics::RobotDescription& robot);

}  // namespace valved
