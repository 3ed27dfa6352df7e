#include "daemon/config/core_params.hpp"

#include <cmath>

#include "daemon/config/kinematics_params.hpp"

namespace valved {

fsm::CoreParams to_core_params(const Config& c) noexcept {
  fsm::CoreParams p;
  p.control = to_controller_params(c.control);
  p.max_measurement_age_s = c.control.max_measurement_age_s;
  p.robot_state_timeout_s = c.control.robot_state_timeout_s;
  p.vision_down_s = c.control.vision_down_s;
  p.joint_accel_limit = c.control.joint_accel_limit;
  p.stall_timeout_s = c.control.stall_timeout_s;
  p.line_damping_max = c.control.line_damping_max;
  p.line_kp = c.control.line_kp;
  p.plan_retreat_m = c.control.plan_retreat_m;
  p.arm_near_m = c.control.arm_near_m;
  p.arm_keep_out_m = c.control.arm_keep_out_m;
  p.arm_guard_m = c.control.arm_guard_m;
  p.swing = {c.control.swing_s0_rad, c.control.swing_s1_rad, c.control.swing_e1_rad};
  p.plan_joint_speed = c.control.plan_joint_speed;
  p.head_fx_px = c.cameras.head.fx;
  p.head_cx_px = c.cameras.head.cx;
  p.head_fy_px = c.cameras.head.fy;
  p.head_cy_px = c.cameras.head.cy;

  const ProcedureConfig& s = c.procedure;
  fsm::MachineParams& m = p.machine;
  m.head_sweep_min_rad = s.head_sweep_min_rad;
  m.head_sweep_max_rad = s.head_sweep_max_rad;
  m.head_speed_rad_s = s.head_speed_rad_s;
  m.looking_radius_m = s.looking_radius_m;
  m.looking_height_m = s.looking_height_m;
  m.looking_pitch_rad = s.looking_pitch_rad;
  m.zoom_distance_m = s.zoom_distance_m;
  m.zoom_frontal_weight = s.zoom_frontal_weight;
  m.zoom_via_m = s.zoom_via_m;
  m.retreat_beyond_m = s.retreat_beyond_m;
  m.centring_tolerance_m = s.centring_tolerance_m;
  m.zoom_limit_factor = s.zoom_limit_factor;
  m.search_shift_s = s.search_shift_s;
  m.search_shift_m = s.search_shift_m;
  m.reach_check_after_s = s.reach_check_after_s;
  m.reach_good_margin = s.reach_good_margin;
  m.return_backoff_m = s.return_backoff_m;
  m.arm_near_m = c.control.arm_near_m;
  m.samples_per_estimate = s.samples_per_estimate;
  m.filter_gate_rad = s.filter_gate_rad;
  m.filter_sigmas = s.filter_sigmas;
  m.approach_standoff_m = s.approach_standoff_m;
  m.refine_samples = s.refine_samples;
  m.insertion_depth_m = s.insertion_depth_m;
  m.approach_margin_m = s.approach_margin_m;
  m.approach_speed_m_s = s.approach_speed_m_s;
  m.approach_servo_gain = s.approach_servo_gain;
  m.approach_servo_max_m = s.approach_servo_max_m;
  m.turn_speed_rad_s = s.turn_speed_rad_s;
  m.turn_play_rad = s.turn_play_deg * M_PI / 180.0;
  m.max_turn_extra_rad = s.max_turn_extra_deg * M_PI / 180.0;
  m.turn_verify_short_rad = s.turn_verify_short_deg * M_PI / 180.0;
  m.spoke_count = s.spoke_count;
  m.led_spoke_offset_rad = s.led_spoke_offset_rad;
  m.max_search_attempts = s.max_search_attempts;
  m.park_backoff_m = s.park_backoff_m;
  for (int i = 0; i < 7; ++i) {
    m.park_q[0][i] = s.park_left_rad[static_cast<std::size_t>(i)];
    m.park_q[1][i] = s.park_right_rad[static_cast<std::size_t>(i)];
  }
  m.t_wait_s = s.t_wait_s;
  m.occlusion_timeout_s = s.occlusion_timeout_s;
  m.switched_off_s = s.switched_off_s;
  m.step_timeout_s = s.step_timeout_s;
  m.panels = s.panels;
  m.valves_per_panel = s.valves_per_panel;
  m.max_turn_rad = s.max_turn_deg * M_PI / 180.0;
  return p;
}

}  // namespace valved
