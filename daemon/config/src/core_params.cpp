#include "daemon/config/core_params.hpp"

#include <cmath>

namespace valved {

fsm::CoreParams to_core_params(const Config& c) noexcept {
  fsm::CoreParams p = c.core;
  p.control = c.control;
  p.machine = c.procedure;
  // What the core takes from keys of other sections, or in other units.
  p.machine.arm_near_m = c.core.arm_near_m;  // control.arm_near_m: the return's stop, as the planned moves'
  p.machine.max_turn_rad = c.procedure.max_turn_deg * M_PI / 180.0;
  p.machine.valves = fsm::ValveLayout::uniform(c.procedure.panels, c.procedure.valves_per_panel);
  p.head_camera = c.cameras.head;
  return p;
}

}  // namespace valved
