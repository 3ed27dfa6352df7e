#pragma once
/// The head: one pan joint about the base z and the head camera on it (sec. 4, Head Search).

#include "kinematics/robot_description.hpp"
#include "kinematics/types.hpp"

namespace kinematics {

class Head {
 public:
  explicit Head(const HeadDescription& description);

  /// Base -> head camera optical frame at pan angle `pan_rad`. RT-safe.
  Pose camera_pose(double pan_rad) const noexcept;
  double lower() const noexcept { return lower_; }              ///< [rad]
  double upper() const noexcept { return upper_; }              ///< [rad]
  double velocity_limit() const noexcept { return velocity_; }  ///< [rad/s]

 private:
  Pose origin_;
  Eigen::Vector3d axis_;
  Pose head_to_camera_;
  double lower_, upper_, velocity_;
};

/// One period of a rate-limited pan towards a target angle.
struct HeadPanCommand {
  double position_rad = 0.0;    ///< setpoint for the end of this period, within the limits
  double velocity_rad_s = 0.0;  ///< the speed that reaches it
  bool arrived = false;         ///< the setpoint is the (clamped) target
};

/// Steps the pan from `current_rad` towards `target_rad` (clamped to the joint limits) by at
/// most min(speed_rad_s, velocity limit) * period_s, never overshooting. RT-safe.
HeadPanCommand head_pan_step(const Head& head, double current_rad, double target_rad, double speed_rad_s,
                             double period_s) noexcept;

}  // namespace kinematics
