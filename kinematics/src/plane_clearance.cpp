#include "kinematics/plane_clearance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "kinematics/arm_clearance.hpp"

namespace kinematics {

double hand_plane_distance(const Arm& arm, ArmData& data, const JointVector& q, const Eigen::Vector3d& point,
                           const Eigen::Vector3d& normal) noexcept {
  const CentreLine line = centre_line(arm, data, q);
  // A straight segment's distance to a plane is least at one of its ends.
  return std::min((line[2] - point).dot(normal), (line[3] - point).dot(normal));
}

bool joint_path_keeps_in_front(const Arm& arm, ArmData& data, const JointVector& from, const JointVector& to,
                               const Eigen::Vector3d& point, const Eigen::Vector3d& normal, double keep_out_m,
                               double step_rad) noexcept {
  constexpr double kTolerance = 1e-3;
  const double widest = (to - from).cwiseAbs().maxCoeff();
  const int n = std::max(1, static_cast<int>(std::ceil(widest / std::max(step_rad, 1e-3))));
  const double start = hand_plane_distance(arm, data, from, point, normal);
  const double floor = std::min(keep_out_m, start - kTolerance);
  for (int k = 1; k <= n; ++k) {
    const JointVector q = from + (to - from) * (static_cast<double>(k) / n);
    if (hand_plane_distance(arm, data, q, point, normal) < floor) return false;
  }
  return true;
}

}  // namespace kinematics
