#pragma once
/// The bridge from the daemon's config to the control core's plain parameters.

#include "daemon/config/config.hpp"
#include "fsm/control_core.hpp"

namespace valved {

/// Config (validated by load_config) -> fsm::CoreParams: control law, procedure, timeouts.
fsm::CoreParams to_core_params(const Config& config) noexcept;

}  // namespace valved
