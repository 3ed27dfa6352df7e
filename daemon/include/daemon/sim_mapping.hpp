#pragma once
/// What the simulator's backends (the daemon's sim backend and the lock-step runner) translate:
/// the scene's flat valve index to the operator's PANEL/VALVE numbers.

#include "daemon/config.hpp"
#include "fsm/inputs.hpp"
#include "fsm/job.hpp"
#include "sim/camera_renderer.hpp"
#include "sim/operator_schedule.hpp"
#include "sim/scene.hpp"

namespace valved {

/// (panel, valve) numbers, 1-based, of a flat valve index; {0, 0} when there is no such valve.
fsm::ValveId valve_id(const sim::Scene& scene, int flat) noexcept;

/// The core's target command for the scene operator's "valve lit" event (`lit.kind` kLit).
fsm::Command lit_command(const sim::Scene& scene, const sim::OperatorEvent& lit) noexcept;

}  // namespace valved
