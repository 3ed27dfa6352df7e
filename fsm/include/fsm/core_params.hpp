#pragma once
/// fsm::CoreParams: what the control core, and the planner beside it, are configured with.

#include "fsm/joint_legs.hpp"
#include "fsm/params.hpp"
#include "kinematics/control_law.hpp"
#include "vision/camera_model.hpp"

namespace fsm {

struct CoreParams {
  kinematics::ControllerParams control;
  MachineParams machine;
  double max_measurement_age_s = 0.3;  ///< older camera results are stale
  double robot_state_timeout_s = 0.1;  ///< no joint reading this long: fault
  double vision_down_s = 2.0;          ///< the active camera silent this long: fault
  double joint_accel_limit = 6.0;      ///< |d qdot / dt| cap [rad/s^2]: commands ramp
  double stall_timeout_s = 4.0;        ///< no progress this long toward a pose: unreachable
  double line_accel_m_s2 = 0.1;        ///< approach/retreat acceleration
  double line_damping_max = 0.01;      ///< damping cap on lines: the cap bends a tracked line sideways
  double line_kp = 0.8;                ///< position gain tracking a line [1/s]
  vision::CameraModel head_camera;     ///< the head camera, for the bearing of a set
  int reached_ticks = 5;               ///< converged this many ticks in a row = reached
  /// Planned poses (ArmRequest::plan): a posture whose joints all keep this normalized margin
  /// (0 at a limit, 1 at mid-range) at the target and at the line's end is good enough.
  double plan_min_margin = 0.05;
  double plan_joint_speed = 0.6;  ///< fastest joint of a planned joint-space move [rad/s]
  double plan_backoff_m = 0.1;    ///< a planned joint-space move ends this far behind its target
  /// ... and starts this far behind where the gripper is, backed straight out along its axis: a
  /// joint-space path swings the hand, which near the wheel is a neighbouring wheel's layer.
  double plan_retreat_m = 0.1;
  /// ... but stops where it closes on the other arm inside this (kinematics::closing_on) [m].
  double arm_near_m = 0.3;
  /// A planned joint-space move keeps the arms' centre lines this far apart on its way [m]: the
  /// links are about 0.1 m thick.
  double arm_keep_out_m = 0.15;
  /// ... and the hand this far in front of the wheel's plane, where its neighbours stand, when the
  /// machine knows the wheel (kinematics::joint_path_keeps_in_front) [m] (0: not checked).
  double wheel_keep_out_m = 0.08;
  /// No command ever brings the arms' centre lines closer than this [m] (0: no guard).
  double arm_guard_m = 0.11;
  SwingPosture swing;  ///< how a planned joint-space move swings the arm across (fsm::joint_legs)
};

}  // namespace fsm
