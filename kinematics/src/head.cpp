#include "kinematics/head.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace kinematics {

Head::Head(const HeadDescription& d)
    : origin_(to_pose(d.pan.origin)),
      axis_(d.pan.axis.normalized()),
      head_to_camera_(to_pose(d.head_to_camera)),
      lower_(d.pan.lower),
      upper_(d.pan.upper),
      velocity_(d.pan.velocity) {
  if (!(lower_ < upper_)) throw std::invalid_argument("head pan: lower must be below upper");
  if (!(velocity_ > 0.0)) throw std::invalid_argument("head pan: velocity limit must be > 0");
}

Pose Head::camera_pose(double pan_rad) const noexcept {
  Pose t = origin_;
  t.linear() = origin_.linear() * Eigen::AngleAxisd(pan_rad, axis_).toRotationMatrix();
  return t * head_to_camera_;
}

HeadPanCommand head_pan_step(const Head& head, double current_rad, double target_rad, double speed_rad_s,
                             double period_s) noexcept {
  HeadPanCommand c;
  if (!std::isfinite(current_rad) || !std::isfinite(target_rad) || !(period_s > 0.0)) {
    c.position_rad = std::isfinite(current_rad) ? std::clamp(current_rad, head.lower(), head.upper()) : 0.0;
    return c;
  }
  const double goal = std::clamp(target_rad, head.lower(), head.upper());
  const double speed = std::max(0.0, std::min(speed_rad_s, head.velocity_limit()));
  const double max_step = speed * period_s;
  const double delta = goal - current_rad;
  if (std::abs(delta) <= max_step) {
    c.position_rad = goal;
    c.arrived = true;
  } else {
    c.position_rad = current_rad + std::copysign(max_step, delta);
  }
  c.velocity_rad_s = (c.position_rad - current_rad) / period_s;
  return c;
}

}  // namespace kinematics
