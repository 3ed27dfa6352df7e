#pragma once
/// What the simulator's backends (the daemon's sim backend and the lock-step runner) translate:
/// the scene's flat valve index to the operator's PANEL/VALVE numbers, and the scene's valve
/// names to the operator's.

#include "daemon/config/config.hpp"
#include "daemon/drivers/daemon_valve_names.hpp"
#include "fsm/inputs.hpp"
#include "fsm/job.hpp"
#include "sim/camera_renderer.hpp"
#include "sim/operator_schedule.hpp"
#include "sim/scene.hpp"

namespace valved {

/// The operator's names of the scene's valves ("left/b", and the numbers "1/2", "P1/V2").
ValveNames valve_names(const sim::Scene& scene);

/// (panel, valve) numbers, 1-based, of a flat valve index; {0, 0} when there is no such valve.
fsm::ValveId valve_id(const sim::Scene& scene, int flat) noexcept;

/// The core's target command for the scene operator's "valve lit" event (`lit.kind` kLit).
fsm::Command lit_command(const sim::Scene& scene, const sim::OperatorEvent& lit) noexcept;

}  // namespace valved
