#include "kinematics/line_reference.hpp"

#include <algorithm>
#include <cmath>

namespace kinematics {

LineReference::LineReference(const Pose& start, const Eigen::Vector3d& direction_base, double length_m,
                             double speed_m_s, double acceleration_m_s2) noexcept
    : start_(start), direction_(Eigen::Vector3d::Zero()), length_(0.0), speed_(0.0), accel_(0.0) {
  const double n = direction_base.norm();
  if (!(n > 1e-12) || !std::isfinite(n) || !(length_m > 0.0) || !std::isfinite(length_m)) return;
  direction_ = direction_base / n;
  length_ = length_m;
  if (!(speed_m_s > 0.0) || !(acceleration_m_s2 > 0.0) || !std::isfinite(speed_m_s) ||
      !std::isfinite(acceleration_m_s2)) {
    return;  // duration 0: the reference is the end of the line at once
  }
  accel_ = acceleration_m_s2;
  // Trapezoid, or a triangle when the line is too short to reach cruise speed.
  speed_ = std::min(speed_m_s, std::sqrt(accel_ * length_));
  t_accel_ = speed_ / accel_;
  d_accel_ = 0.5 * speed_ * t_accel_;
  duration_ = 2.0 * t_accel_ + (length_ - 2.0 * d_accel_) / speed_;
}

double LineReference::distance(double t) const noexcept {
  if (!(duration_ > 0.0)) return length_;
  if (!(t > 0.0)) return 0.0;
  if (t >= duration_) return length_;
  if (t < t_accel_) return 0.5 * accel_ * t * t;
  const double t_brake = duration_ - t_accel_;
  if (t <= t_brake) return d_accel_ + speed_ * (t - t_accel_);
  const double r = duration_ - t;
  return length_ - 0.5 * accel_ * r * r;
}

Pose LineReference::pose(double t) const noexcept {
  Pose p = start_;
  p.translation() += distance(t) * direction_;
  return p;
}

Twist LineReference::twist(double t) const noexcept {
  double v = 0.0;
  if (duration_ > 0.0 && t > 0.0 && t < duration_) {
    v = std::min({speed_, accel_ * t, accel_ * (duration_ - t)});
  }
  Twist out = Twist::Zero();
  out.head<3>() = v * direction_;
  return out;
}

LineReference LineReference::reversed() const noexcept {
  LineReference r = *this;
  r.start_ = pose(duration_ + 1.0);
  r.direction_ = -direction_;
  return r;
}

}  // namespace kinematics
