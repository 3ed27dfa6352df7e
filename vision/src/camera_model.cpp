#include "vision/camera_model.hpp"

#include <cmath>

namespace vision {

bool CameraModel::distorted() const {
  for (double d : distortion) {
    if (d != 0.0) return true;
  }
  return false;
}

bool CameraModel::project(const Eigen::Vector3d& p, Eigen::Vector2d& px) const {
  if (!(p.z() > 0.0)) return false;
  double x = p.x() / p.z(), y = p.y() / p.z();
  if (distorted()) {
    const auto& D = distortion;
    const double r2 = x * x + y * y;
    const double radial = 1 + D[0] * r2 + D[1] * r2 * r2 + D[4] * r2 * r2 * r2;
    const double xd = x * radial + 2 * D[2] * x * y + D[3] * (r2 + 2 * x * x);
    const double yd = y * radial + D[2] * (r2 + 2 * y * y) + 2 * D[3] * x * y;
    x = xd;
    y = yd;
  }
  px = Eigen::Vector2d(fx * x + cx, fy * y + cy);
  return true;
}

Eigen::Vector2d CameraModel::normalize(const Eigen::Vector2d& px) const {
  const double xd = (px.x() - cx) / fx, yd = (px.y() - cy) / fy;
  if (!distorted()) return {xd, yd};
  // Fixed-point inversion as cv::undistortPoints does; converges in a few steps for the
  // moderate distortion of real lenses.
  const auto& D = distortion;
  double x = xd, y = yd;
  for (int it = 0; it < 20; ++it) {
    const double r2 = x * x + y * y;
    const double radial = 1 + D[0] * r2 + D[1] * r2 * r2 + D[4] * r2 * r2 * r2;
    const double dx = 2 * D[2] * x * y + D[3] * (r2 + 2 * x * x);
    const double dy = D[2] * (r2 + 2 * y * y) + 2 * D[3] * x * y;
    const double nx = (xd - dx) / radial, ny = (yd - dy) / radial;
    const double change = std::abs(nx - x) + std::abs(ny - y);
    x = nx;
    y = ny;
    if (change < 1e-12) break;
  }
  return {x, y};
}

Eigen::Vector2d CameraModel::undistort_pixel(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d n = normalize(px);
  return {fx * n.x() + cx, fy * n.y() + cy};
}

}  // namespace vision
