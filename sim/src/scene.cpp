#include "sim/scene.hpp"

#include <cmath>

namespace sim {

Eigen::Isometry3d panel_to_valve(const Valve& valve) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(valve.at_panel.x(), valve.at_panel.y(), valve.standoff);
  T.linear() = (Eigen::AngleAxisd(valve.tilt.x(), Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(valve.tilt.y(), Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  return T;
}

std::array<Eigen::Vector3d, 4> nominal_leds(const Valve& valve, const LedSpec& spec) {
  std::array<Eigen::Vector3d, 4> p;
  for (int i = 0; i < 4; ++i) {
    const double a = valve.spoke_angle0 + spec.angle0 + 0.5 * M_PI * i;
    p[i] =
        Eigen::Vector3d(spec.radius_on_wheel * std::cos(a), spec.radius_on_wheel * std::sin(a), spec.front);
  }
  return p;
}

std::string qualified_name(const Scene& scene, int panel, int valve) {
  return scene.panels[panel].name + "/" + scene.panels[panel].valves[valve].name;
}

int valve_index(const Scene& scene, const std::string& qualified) {
  int k = 0;
  for (std::size_t p = 0; p < scene.panels.size(); ++p) {
    for (std::size_t v = 0; v < scene.panels[p].valves.size(); ++v, ++k) {
      if (qualified_name(scene, static_cast<int>(p), static_cast<int>(v)) == qualified) return k;
    }
  }
  return -1;
}

int valve_count(const Scene& scene) {
  int n = 0;
  for (const Panel& p : scene.panels) n += static_cast<int>(p.valves.size());
  return n;
}

}  // namespace sim
