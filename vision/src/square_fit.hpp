#pragma once
// Private: ordering four image points and testing whether they can be a square seen by a
// calibrated camera. Allocation-free.

#include <array>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vision::detail {

/// Sorts four points clockwise on screen (image y down) starting from the top-left one.
/// Returns false when they do not form a strictly convex quadrilateral.
inline bool order_square(std::array<Eigen::Vector2d, 4>& p) {
  const Eigen::Vector2d c = 0.25 * (p[0] + p[1] + p[2] + p[3]);
  std::array<double, 4> ang;
  for (int i = 0; i < 4; ++i) ang[i] = std::atan2(p[i].y() - c.y(), p[i].x() - c.x());
  for (int i = 1; i < 4; ++i) {  // insertion sort by angle (clockwise on screen)
    for (int j = i; j > 0 && ang[j] < ang[j - 1]; --j) {
      std::swap(ang[j], ang[j - 1]);
      std::swap(p[j], p[j - 1]);
    }
  }
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d a = p[(i + 1) % 4] - p[i], b = p[(i + 2) % 4] - p[(i + 1) % 4];
    if (a.x() * b.y() - a.y() * b.x() <= 0.0) return false;
  }
  // Top-left: angle nearest -3pi/4.
  int first = 0;
  double best = 1e9;
  for (int i = 0; i < 4; ++i) {
    double d = std::abs(std::remainder(ang[i] + 0.75 * M_PI, 2.0 * M_PI));
    if (d < best) {
      best = d;
      first = i;
    }
  }
  std::array<Eigen::Vector2d, 4> r;
  for (int i = 0; i < 4; ++i) r[i] = p[(first + i) % 4];
  p = r;
  return true;
}

struct SquareFit {
  double error = 1e9;             ///< hypot(cos of the corner angle, log of the side ratio) in 3D
  double distance = 0.0;          ///< camera to the square's centre [m]
  double tilt = 0.0;              ///< square normal vs line of sight [rad]
  std::array<double, 4> depth{};  ///< each corner's z in the camera frame [m]
};

/// Metric fit of four convex, clockwise-ordered points in normalized coordinates: the plane
/// homography from the unit square (Heckbert's closed form) must be K^-1 H = [s r1, s r2, t].
inline SquareFit fit_square(const std::array<Eigen::Vector2d, 4>& q, double side_m) {
  SquareFit f;
  // Unit square (0,0) (1,0) (1,1) (0,1) -> q0..q3.
  const double x0 = q[0].x(), y0 = q[0].y(), x1 = q[1].x(), y1 = q[1].y();
  const double x2 = q[2].x(), y2 = q[2].y(), x3 = q[3].x(), y3 = q[3].y();
  const double sx = x0 - x1 + x2 - x3, sy = y0 - y1 + y2 - y3;
  const double dx1 = x1 - x2, dx2 = x3 - x2, dy1 = y1 - y2, dy2 = y3 - y2;
  const double det = dx1 * dy2 - dx2 * dy1;
  if (std::abs(det) < 1e-15) return f;
  const double g = (sx * dy2 - dx2 * sy) / det, h = (dx1 * sy - sx * dy1) / det;
  const Eigen::Vector3d h1(x1 - x0 + g * x1, y1 - y0 + g * y1, g);
  const Eigen::Vector3d h2(x3 - x0 + h * x3, y3 - y0 + h * y3, h);
  const Eigen::Vector3d h3(x0, y0, 1.0);
  const double n1 = h1.norm(), n2 = h2.norm();
  if (n1 < 1e-12 || n2 < 1e-12) return f;
  const double cosang = h1.dot(h2) / (n1 * n2);
  const double lr = std::log(n1 / n2);
  f.error = std::sqrt(cosang * cosang + lr * lr);
  const double k = 0.5 * (n1 + n2);
  const Eigen::Vector3d corner = h3 * (side_m / k);
  const Eigen::Vector3d centre = corner + 0.5 * (h1 + h2) * (side_m / k);
  f.distance = centre.norm();
  f.depth = {corner.z(), corner.z() + h1.z() * (side_m / k), corner.z() + (h1.z() + h2.z()) * (side_m / k),
             corner.z() + h2.z() * (side_m / k)};
  const Eigen::Vector3d n = (h1 / n1).cross(h2 / n2).normalized();
  f.tilt = std::acos(std::min(1.0, std::abs(n.dot(centre.normalized()))));
  if (!(centre.z() > 0.0)) f.error = 1e9;
  return f;
}

}  // namespace vision::detail
