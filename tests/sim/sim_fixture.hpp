#pragma once
// Shared set-up of the simulator tests: the real robot model and scenes from etc/.

#include <string>

#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace sim_test {

inline std::string etc(const std::string& rel) {
  return std::string(VALVED_SOURCE_DIR) + "/etc/" + rel;
}

inline const kinematics::RobotDescription& robot() {
  static const kinematics::RobotDescription r = valved::load_robot_description(etc("robot/baxter.yaml"));
  return r;
}

inline const sim::Scene& paper() {
  static const sim::Scene s = valved::load_scene(etc("scenes/paper.yaml"), robot());
  return s;
}

// A scene of one valve whose frame is T_base_valve (panel behind it at the valve's standoff),
// no errors, no noise: the controlled set-up for scripted tests.
inline sim::Scene single_valve(const Eigen::Isometry3d& T_base_valve, double spoke_angle0 = 0.0) {
  sim::Scene s;
  s.name = "single";
  sim::Valve v;
  v.name = "v";
  v.spoke_angle0 = spoke_angle0;
  v.leds = sim::nominal_leds(v, s.leds);
  sim::Panel p;
  p.name = "p";
  p.width = p.height = 0.4;
  p.T_base_panel = T_base_valve * sim::panel_to_valve(v).inverse();
  p.valves.push_back(v);
  s.panels.push_back(p);
  s.robot.encoder_noise = 0.0;
  s.robot.start_q = robot().neutral;
  s.conditions.noise_sigma = 0.0;
  s.conditions.blur_sigma_px = 0.0;
  return s;
}

}  // namespace sim_test
