#pragma once
/// The bridge from the daemon's `control:` config section to the kinematics module's plain
/// parameter struct.

#include "daemon/config/config.hpp"
#include "kinematics/controller_params.hpp"

namespace valved {

/// ControlConfig (validated by load_config) -> kinematics::ControllerParams, field by field.
kinematics::ControllerParams to_controller_params(const ControlConfig& control) noexcept;

}  // namespace valved
