#pragma once
/// Parameters of the operating procedure (sec. 4). Plain data: the daemon fills it from the
/// `procedure:` section of its config.

#include "fsm/valve_layout.hpp"
#include "kinematics/types.hpp"

namespace fsm {

struct MachineParams {
  // Step 1, Head Search.
  double head_sweep_min_rad = -1.3;
  double head_sweep_max_rad = 1.3;
  double head_speed_rad_s = 0.4;
  /// This many full sweeps of the range without a lit set in R: the valve is not found (a dark
  /// or hidden valve would otherwise be swept for until the operator gives up).
  int not_found_sweeps = 2;
  // Step 2, Arm Search: p_l = [r cos(theta), r sin(theta), z_l] in the base frame (x forward):
  // the paper writes [r sin, r cos, z_l] with theta measured from its own y axis.
  double looking_radius_m = 0.55;
  double looking_height_m = 0.25;
  double looking_pitch_rad = 0.0;  ///< view tilted down by this [rad]
  /// With the head's fix on the valve: the looking camera this far from it on its view axis, no
  /// farther out than looking_radius_m, within looking_height_m +- looking_height_range_m
  /// (0: always the paper's fixed p_l) [m] ...
  double looking_distance_m = 0.0;
  double looking_height_range_m = 0.15;
  /// ... used only where p_l would see the fix farther off its view axis than this, or nearer than
  /// 0.6 or farther than 1.5 looking distances [rad].
  double looking_off_axis_rad = 0.5;
  /// A camera farther out than the looking radius plus this first comes straight in to it.
  double retreat_beyond_m = 0.1;
  // Step 3, Zoom & Centralization.
  double zoom_distance_m = 0.40;     ///< d: camera to valve
  double zoom_frontal_weight = 0.5;  ///< step 3 view: 0 along the line of sight, 1 along the normal
  /// Step 3 goes first to this much beyond d on the same view axis, then straight in: the looking
  /// pose can leave the fingers just in front of a neighbouring wheel, and the line of sight to a
  /// steep lower valve passes it, so the hand turns and crosses only out there.
  double zoom_via_m = 0.15;
  double centring_tolerance_m = 0.004;  ///< lateral valve offset in the camera frame to call it centred
  double search_shift_s = 1.5;   ///< step 2: nothing seen this long at a looking pose: look from beside it
  double search_shift_m = 0.08;  ///< ... this far across the bearing (three quarters of it up or down)
  double reach_check_after_s = 1.0;  ///< step 3: the arms' reach is checked this long into it
  /// Step 3: an arm whose steps 5-6 posture has less joint-limit margin than this (0 at a limit,
  /// 1 mid-range) gives the valve to the other arm if that one has this much.
  double reach_good_margin = 0.05;
  double zoom_limit_factor = 1.5;  ///< zoom stopped short by reach: estimate if within this times d
  // Step 4, Pose Estimation.
  int samples_per_estimate = 20;
  double filter_gate_rad = 1.3;  ///< drop |alpha| or |beta| above this (paper)
  double filter_sigmas = 2.0;    ///< drop samples beyond this many sigma (paper)
  // Steps 5-6.
  int refine_samples = 5;  ///< step 5: centre and normal re-measured this many frames at the standoff
  double approach_standoff_m = 0.15;  ///< gripper endpoint to the wheel plane before the line
  double insertion_depth_m = 0.035;   ///< fingertips past the wheel plane at the end of the line
  double approach_margin_m = 0.01;    ///< security value subtracted from d_t (paper)
  double approach_speed_m_s = 0.05;
  double return_backoff_m = 0.1;  ///< the return backs off this far from the standoff before joint space
  /// ... but stops where it closes on the other arm inside this (kinematics::closing_on) [m].
  double arm_near_m = 0.3;
  /// Step 6a, closed on the hand camera: each new view of the centre moves the line's end sideways
  /// by this fraction of the lateral error, within approach_servo_max_m of the step-5 estimate.
  /// Camera and gripper move together, so the arm model's drift along the line cancels.
  double approach_servo_gain = 0.3;
  double approach_servo_max_m = 0.01;
  double turn_speed_rad_s = 0.5;
  double turn_play_rad = 0.2;         ///< free rotation of the fingers between the spokes before they push
  double turn_tolerance_rad = 0.035;  ///< the wheel's turn, watched through its LEDs, is done within this
  /// Step 6c: back at the standoff, a wheel seen this far short of the asked turn is gone into
  /// again, once, for the rest (0: not looked at) [rad].
  double turn_verify_short_rad = 0.14;
  /// At most this much more turn when the LEDs say the wheel fell short: the rest of the play's
  /// spread. A larger shortfall than the play explains is a bad view, not a short turn.
  double max_turn_extra_rad = 0.16;
  int spoke_count = 4;                ///< the roll phi puts the fingers between spokes
  double led_spoke_offset_rad = 0.0;  ///< angle from an LED to the nearest spoke
  // The last joint (w2), filled from the arm model by the control core: the alignment's roll is
  // chosen so that the turn fits between its limits.
  double wrist_lower_rad[2] = {-3.059, -3.059};  ///< per side (left, right), limits less the margin
  double wrist_upper_rad[2] = {3.059, 3.059};
  double wrist_axis_sign[2] = {1.0, 1.0};
  int max_search_attempts = 3;  ///< Head Search restarts before a job fails
  /// An arm parked from near a wheel first backs its gripper out this far along its axis [m].
  double park_backoff_m = 0.2;
  /// Where an arm waits out of the other's way (per side: left, right) [rad]: before an arm works
  /// on the other side's panel, or on its own while the other still stands at it. The control
  /// core keeps it inside the joint limits less the margin.
  kinematics::JointVector park_q[2] = {
      (kinematics::JointVector() << 0.6, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0).finished(),
      (kinematics::JointVector() << -0.6, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0).finished()};
  // When a motion counts as reached: coarse for the looking and zoom poses (the camera only
  // needs to see; the servo refines), fine for the alignment the straight line starts from.
  double coarse_position_tolerance_m = 0.01;
  double coarse_orientation_tolerance_rad = 0.035;
  double fine_position_tolerance_m = 0.002;
  double fine_orientation_tolerance_rad = 0.0087;
  // Timing.
  double t_wait_s = 10.0;            ///< T_wait watching the same panel
  double occlusion_timeout_s = 5.0;  ///< LEDs lost this long in steps 2-4: back to Head Search
  double switched_off_s = 1.0;       ///< no LEDs this long in steps 5-6a: the valve was switched off
  double step_timeout_s = 60.0;      ///< any step taking longer fails the job
  // Commands.
  /// The valves a job may name: a scene's own panels, or the config's panels of equal size.
  ValveLayout valves = ValveLayout::uniform(2, 4);
  double max_turn_rad = 6.2831853;  ///< largest accepted turn
};

}  // namespace fsm
