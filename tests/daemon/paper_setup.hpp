#pragma once
// The shipped configuration, robot model and the paper's scene, loaded as valved loads them.
#include <string>

#include "daemon/config/config.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"

namespace valved_test {

struct Paper {
  std::string root = VALVED_SOURCE_DIR;
  valved::Config config = valved::load_config(root + "/etc/valved.yaml");
  kinematics::RobotDescription robot = valved::load_robot(config);
  sim::Scene scene = valved::load_scene(root + "/etc/scenes/paper.yaml", robot);
};

}  // namespace valved_test
