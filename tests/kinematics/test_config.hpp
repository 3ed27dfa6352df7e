#pragma once
// The controller parameters the daemon runs with: etc/valved.yaml through load_config.

#include "daemon/config/config.hpp"

namespace kinematics_test {

inline const kinematics::ControllerParams& params() {
  static const kinematics::ControllerParams p =
      valved::load_config(VALVED_SOURCE_DIR "/etc/valved.yaml").control;
  return p;
}

}  // namespace kinematics_test
