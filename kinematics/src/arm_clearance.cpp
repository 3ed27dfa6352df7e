#include "kinematics/arm_clearance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "kinematics/forward_kinematics.hpp"

namespace kinematics {

CentreLine centre_line(const Arm& arm, ArmData& data, const JointVector& q) noexcept {
  const Eigen::Vector3d tip = forward(arm, data, q, ToolFrame::kGripper).translation();
  return {data.joint_position[1], data.joint_position[3], data.joint_position[5], tip};
}

// Closest points of segments p1q1 and p2q2 (Ericson, Real-Time Collision Detection, 5.1.9).
double segment_distance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                        const Eigen::Vector3d& q2) noexcept {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= 1e-18 && e <= 1e-18) return r.norm();
  if (a <= 1e-18) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-18) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-18 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p1 + d1 * s) - (p2 + d2 * t)).norm();
}

double centre_line_distance(const CentreLine& a, const CentreLine& b) noexcept {
  double least = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < a.size(); ++i)
    for (std::size_t j = 0; j + 1 < b.size(); ++j)
      least = std::min(least, segment_distance(a[i], a[i + 1], b[j], b[j + 1]));
  return least;
}

double joint_path_clearance(const Arm& arm, ArmData& data, const JointVector& from, const JointVector& to,
                            const CentreLine& other, double step_rad) noexcept {
  const double widest = (to - from).cwiseAbs().maxCoeff();
  const int n = std::max(1, static_cast<int>(std::ceil(widest / std::max(step_rad, 1e-3))));
  double least = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= n; ++k) {
    const JointVector q = from + (to - from) * (static_cast<double>(k) / n);
    least = std::min(least, centre_line_distance(centre_line(arm, data, q), other));
  }
  return least;
}

bool joint_path_keeps_clear(const Arm& arm, ArmData& data, const JointVector& from, const JointVector& to,
                            const CentreLine& other, double keep_out_m, double step_rad) noexcept {
  constexpr double kTolerance = 1e-3;
  const double least = joint_path_clearance(arm, data, from, to, other, step_rad);
  if (least >= keep_out_m) return true;
  const double start = centre_line_distance(centre_line(arm, data, from), other);
  return least >= start - kTolerance;
}

}  // namespace kinematics
