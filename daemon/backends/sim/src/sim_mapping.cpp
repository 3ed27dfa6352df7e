#include "daemon/backends/sim/sim_mapping.hpp"

#include "daemon/drivers/driver_shell.hpp"

namespace valved {

ValveNames valve_names(const sim::Scene& scene) {
  std::vector<std::vector<std::string>> panels(scene.panels.size());
  for (std::size_t p = 0; p < scene.panels.size(); ++p) {
    for (std::size_t v = 0; v < scene.panels[p].valves.size(); ++v) {
      panels[p].push_back(sim::qualified_name(scene, static_cast<int>(p), static_cast<int>(v)));
    }
  }
  return ValveNames(panels);
}

fsm::ValveId valve_id(const sim::Scene& scene, int flat) noexcept {
  int i = 0;
  for (std::size_t p = 0; p < scene.panels.size(); ++p) {
    for (std::size_t v = 0; v < scene.panels[p].valves.size(); ++v, ++i) {
      if (i == flat) return {static_cast<std::uint8_t>(p + 1), static_cast<std::uint8_t>(v + 1)};
    }
  }
  return {};
}

fsm::Command lit_command(const sim::Scene& scene, const sim::OperatorEvent& lit) noexcept {
  return target_command(valve_id(scene, lit.what.valve), lit.what.direction, lit.what.angle);
}

}  // namespace valved
