#pragma once
/// A straight-line Cartesian reference for the approach and retreat of sec. 4 ("we define a
/// straight line as the new reference which the robot arm has to follow"): the tool origin
/// moves from a start pose along a fixed direction, at constant orientation, with a trapezoidal
/// speed profile, and control_step() tracks it with the profile's twist as feedforward.

#include "kinematics/types.hpp"

namespace kinematics {

class LineReference {
 public:
  /// Line from `start` (base -> tool) along `direction_base` (normalised here; zero length gives
  /// a reference that stays at start) for `length_m` >= 0 at cruise `speed_m_s` > 0, accelerating
  /// and braking at `acceleration_m_s2` > 0. Non-positive speed or acceleration is treated as
  /// "arrive immediately". RT-safe.
  LineReference(const Pose& start, const Eigen::Vector3d& direction_base, double length_m, double speed_m_s,
                double acceleration_m_s2 = 0.1) noexcept;

  /// Reference pose at time t_s after the start (start before 0, the end after duration). RT-safe.
  Pose pose(double t_s) const noexcept;
  /// Reference twist at t_s: [direction * speed(t); 0]. RT-safe.
  Twist twist(double t_s) const noexcept;
  /// Distance travelled along the line at t_s [m]. RT-safe.
  double distance(double t_s) const noexcept;
  /// Time to the end of the line [s].
  double duration_s() const noexcept { return duration_; }
  double length_m() const noexcept { return length_; }
  const Eigen::Vector3d& direction() const noexcept { return direction_; }
  /// The same line travelled backwards, from its end back to its start (the retreat). RT-safe.
  LineReference reversed() const noexcept;

 private:
  Pose start_;
  Eigen::Vector3d direction_;
  double length_, speed_, accel_;
  double t_accel_ = 0.0, d_accel_ = 0.0, duration_ = 0.0;
};

}  // namespace kinematics
