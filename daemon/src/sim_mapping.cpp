#include "daemon/sim_mapping.hpp"

#include "daemon/driver_shell.hpp"

namespace valved {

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
  return target_command(valve_id(scene, lit.what.valve),
                        lit.what.direction == sim::Direction::kClockwise ? fsm::Direction::kClockwise
                                                                         : fsm::Direction::kCounterClockwise,
                        lit.what.angle);
}

}  // namespace valved
