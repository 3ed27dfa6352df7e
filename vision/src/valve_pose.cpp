#include "vision/valve_pose.hpp"

#include <algorithm>
#include <cmath>

namespace vision {

double pitch_alpha(const Eigen::Vector3d& n) {
  // eq. (1): eta projected on the y_c-z_c plane, against y_c.
  const Eigen::Vector2d yz(n.y(), n.z());
  const double len = yz.norm();
  if (len < 1e-12) return 0.0;
  return std::acos(std::clamp(yz.x() / len, -1.0, 1.0)) - M_PI / 2;
}

double yaw_beta(const Eigen::Vector3d& n) {
  // eq. (2): eta projected on the x_c-z_c plane, against x_c.
  const Eigen::Vector2d xz(n.x(), n.z());
  const double len = xz.norm();
  if (len < 1e-12) return 0.0;
  return std::acos(std::clamp(xz.x() / len, -1.0, 1.0)) - M_PI / 2;
}

double roll_phi(double gamma) {
  // eq. (3)
  return gamma <= M_PI / 2 ? M_PI / 4 - gamma : M_PI - (M_PI / 4 + gamma);
}

double led_gamma(const Eigen::Vector3d* off, int count, const Eigen::Vector3d& n) {
  // In-plane axes: "horizontal" = camera x projected on the wheel plane; "up" = image up.
  Eigen::Vector3d h = Eigen::Vector3d::UnitX() - n * n.x();
  if (h.norm() < 1e-9) h = Eigen::Vector3d::UnitZ() - n * n.z();
  h.normalize();
  // Counter-clockwise as seen in the image: from +x_c toward -y_c, i.e. about eta (which
  // points toward the camera).
  const Eigen::Vector3d up = n.cross(h);
  double gamma = 0.0, best = 1e9;
  for (int i = 0; i < count; ++i) {
    double a = std::atan2(off[i].dot(up), off[i].dot(h));
    a = std::fmod(a + 2 * M_PI, M_PI);  // the line through the centre: [0, pi)
    const double to_horizontal = std::min(a, M_PI - a);
    if (to_horizontal < best) {
      best = to_horizontal;
      gamma = a;
    }
  }
  return gamma;
}

void complete_angles(ValvePose& p, double side) {
  p.normal_cam = p.R_cam_valve.col(2).normalized();
  p.distance_m = p.position_cam.norm();
  p.alpha_rad = pitch_alpha(p.normal_cam);
  p.beta_rad = yaw_beta(p.normal_cam);
  const double h = 0.5 * side;
  const Eigen::Vector3d off[4] = {
      p.R_cam_valve * Eigen::Vector3d(-h, h, 0), p.R_cam_valve * Eigen::Vector3d(h, h, 0),
      p.R_cam_valve * Eigen::Vector3d(h, -h, 0), p.R_cam_valve * Eigen::Vector3d(-h, -h, 0)};
  p.gamma_rad = led_gamma(off, 4, p.normal_cam);
  p.phi_rad = roll_phi(p.gamma_rad);
}

}  // namespace vision
