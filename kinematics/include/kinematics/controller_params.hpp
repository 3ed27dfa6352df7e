#pragma once
/// The parameters of the kinematic controller, eqs. (11)-(15). Plain data: the daemon's config
/// reads its `control:` section straight into it (valved::ControlConfig derives from it).

namespace kinematics {

struct ControllerParams {
  double period_s = 0.02;                     ///< control period, the horizon of the position-limit check [s]
  double kp = 0.8;                            ///< position gain of eq. (11) [1/s] (paper)
  double ko = 0.7;                            ///< orientation gain of eq. (11) [rad/s] (paper)
  double kj = 20.0;                           ///< joint-limit avoidance gain of eq. (14) (paper)
  double damping_min = 1e-3;                  ///< lower clamp of lambda in eq. (12)
  double damping_max = 0.05;                  ///< upper clamp of lambda in eq. (12)
  double joint_speed_limit = 1.0;             ///< |qdot_i| cap [rad/s]; the URDF limit applies if lower
  double joint_limit_margin = 0.02;           ///< keep this far inside the position limits [rad]
  double position_tolerance_m = 0.001;        ///< "converged" when |e_p| is below this [m]
  double orientation_tolerance_rad = 0.0035;  ///< ... and the rotation error below this [rad]
  /// Floors on the regulated task speed while an error is above its tolerance (0: the paper's
  /// pure eq. (11)). K e decays exponentially and spends seconds on the last millimetres and
  /// tenths of a degree; at the floor the end comes in finite time.
  double min_speed_m_s = 0.0;
  double min_angular_speed_rad_s = 0.0;
};

}  // namespace kinematics
