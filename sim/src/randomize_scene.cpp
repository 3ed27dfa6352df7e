#include "sim/randomize_scene.hpp"

#include <random>

namespace sim {

namespace {

// The arguments of one call are evaluated in an order the compiler picks (gcc: the last first;
// clang: the first first), so Eigen::Vector3d(u(rng), u(rng), u(rng)) made a seed's scene depend
// on the compiler (found building the suite with clang for ASan). Drawn one by one, in gcc's
// order, so every seed keeps the scene it had.
template <class Dist>
Eigen::Vector3d draw3(Dist& d, std::mt19937_64& rng) {
  const double z = d(rng), y = d(rng), x = d(rng);
  return {x, y, z};
}

template <class Dist>
Eigen::Vector2d draw2(Dist& d, std::mt19937_64& rng) {
  const double y = d(rng), x = d(rng);
  return {x, y};
}

}  // namespace

Scene randomize_scene(const Scene& scene, std::uint64_t seed) {
  Scene out = scene;
  if (seed == 0) return out;
  std::mt19937_64 rng(seed * 0xD1B54A32D192ED03ULL + 7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  const Randomization& r = scene.randomize;
  for (std::size_t p = 0; p < out.panels.size(); ++p) {
    Panel& panel = out.panels[p];
    const Eigen::Vector3d centre = panel.T_base_panel.translation();
    const Eigen::AngleAxisd yaw(r.panel_yaw * u(rng), Eigen::Vector3d::UnitZ());
    panel.T_base_panel.linear() = yaw.toRotationMatrix() * panel.T_base_panel.linear();
    panel.T_base_panel.translation() = centre + r.panel_position * draw3(u, rng);
    for (std::size_t v = 0; v < panel.valves.size(); ++v) {
      Valve& valve = panel.valves[v];
      const Valve& orig = scene.panels[p].valves[v];
      // Fixed offsets the file gives (a badly mounted LED) survive the draw.
      const auto nominal_before = nominal_leds(orig, scene.leds);
      valve.at_panel += r.valve_position * draw2(u, rng);
      valve.tilt += r.valve_tilt * draw2(u, rng);
      valve.spoke_angle0 += r.spoke_angle * u(rng);
      const auto nominal_after = nominal_leds(valve, scene.leds);
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector2d e = scene.leds.placement_error * draw2(n, rng);
        const Eigen::Vector3d err(e.x(), e.y(), 0.0);
        valve.leds[i] = nominal_after[i] + (orig.leds[i] - nominal_before[i]) + err;
      }
    }
  }
  return out;
}

}  // namespace sim
