#include "daemon/config/kinematics_params.hpp"

namespace valved {

kinematics::ControllerParams to_controller_params(const ControlConfig& c) noexcept {
  kinematics::ControllerParams p;
  p.period_s = c.period_s;
  p.kp = c.kp;
  p.ko = c.ko;
  p.kj = c.kj;
  p.damping_min = c.damping_min;
  p.damping_max = c.damping_max;
  p.joint_speed_limit = c.joint_speed_limit;
  p.joint_limit_margin = c.joint_limit_margin;
  p.position_tolerance_m = c.position_tolerance_m;
  p.orientation_tolerance_rad = c.orientation_tolerance_rad;
  p.min_speed_m_s = c.min_speed_m_s;
  p.min_angular_speed_rad_s = c.min_angular_speed_rad_s;
  return p;
}

}  // namespace valved
