#pragma once
/// The bridge from the daemon's config to the control core's plain parameters.

#include "daemon/config/config.hpp"
#include "fsm/control_core.hpp"

namespace valved {

/// Config (validated by load_config) -> fsm::CoreParams: Config::core with control and procedure
/// as its control and machine, and the few values the core takes from other keys (the head
/// camera's intrinsics, procedure.max_turn_deg, control.arm_near_m for the machine too).
fsm::CoreParams to_core_params(const Config& config) noexcept;

}  // namespace valved
