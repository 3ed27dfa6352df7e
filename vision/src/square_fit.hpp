#pragma once
// Private: ordering four image points and testing whether they can be a square seen by a
// calibrated camera. Allocation-free.

#include <array>
#include <cmath>

#include <Eigen/Cholesky>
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

struct SquarePose {
  double rms = 1e9;               ///< per-point RMS reprojection residual, normalized units (x f = px)
  double distance = 0.0;          ///< camera to the square's centre [m]
  double tilt = 0.0;              ///< square normal vs line of sight [rad]
  std::array<double, 4> depth{};  ///< each corner's z in the camera frame [m]
};

/// The square pose that best reprojects four convex, clockwise-ordered points in normalized
/// coordinates (least squares over the eight image coordinates; the model's corners are those
/// of PoseEstimator). Unlike fit_square's exact homography, whose perspective terms a small
/// square leaves to the pixel noise, the residual here is in the image, where the noise is: a
/// true square's is about the centroid and placement noise, at any size and distance. Both
/// weak-perspective starts (the planar mirror pair) refined by Gauss-Newton; the better kept.
inline SquarePose pose_square(const std::array<Eigen::Vector2d, 4>& q, double side_m) {
  SquarePose best;
  const double h = 0.5 * side_m;
  const std::array<Eigen::Vector3d, 4> m{Eigen::Vector3d(-h, h, 0), Eigen::Vector3d(h, h, 0),
                                         Eigen::Vector3d(h, -h, 0), Eigen::Vector3d(-h, -h, 0)};
  // Weak perspective in a virtual camera turned to look at the points' centroid (accurate far
  // off-axis too): the image of the model's x and y axes per metre, r1, r2 = z (a1, w1), z (a2, w2).
  const Eigen::Vector3d axis = Eigen::Vector3d(0.25 * (q[0].x() + q[1].x() + q[2].x() + q[3].x()),
                                               0.25 * (q[0].y() + q[1].y() + q[2].y() + q[3].y()), 1.0)
                                   .normalized();
  const Eigen::Matrix3d R_virt_cam =
      Eigen::Quaterniond::FromTwoVectors(axis, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::array<Eigen::Vector2d, 4> v;
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector3d r = R_virt_cam * Eigen::Vector3d(q[i].x(), q[i].y(), 1.0);
    if (!(r.z() > 1e-9)) return best;
    v[i] = r.head<2>() / r.z();
  }
  const Eigen::Vector2d a1 = ((v[1] - v[0]) + (v[2] - v[3])) / (2.0 * side_m);
  const Eigen::Vector2d a2 = ((v[0] - v[3]) + (v[1] - v[2])) / (2.0 * side_m);
  const Eigen::Vector2d c = 0.25 * (v[0] + v[1] + v[2] + v[3]);
  const double a = a1.squaredNorm(), b = a2.squaredNorm(), ab = a1.dot(a2);
  const double det = a * b - ab * ab;
  if (!(det > 1e-18)) return best;
  // z^2 solves 1 - z^2 (a + b) + z^4 det = 0 (|r1| = |r2| = 1, r1 . r2 = 0); the smaller root
  // keeps w1^2, w2^2 >= 0.
  const double disc = std::max(0.0, (a + b) * (a + b) - 4.0 * det);
  const double z2 = ((a + b) - std::sqrt(disc)) / (2.0 * det);
  if (!(z2 > 0.0)) return best;
  const double z = std::sqrt(z2);
  const double w1 = std::sqrt(std::max(0.0, 1.0 - z2 * a));
  const double w2 = w1 > 1e-6 ? -z2 * ab / w1 : std::sqrt(std::max(0.0, 1.0 - z2 * b));
  for (int branch = 0; branch < 2; ++branch) {
    const double sg = branch == 0 ? 1.0 : -1.0;
    Eigen::Vector3d r1(z * a1.x(), z * a1.y(), sg * w1), r2(z * a2.x(), z * a2.y(), sg * w2);
    r1.normalize();
    r2 = (r2 - r1.dot(r2) * r1).normalized();
    Eigen::Matrix3d R_virt;
    R_virt.col(0) = r1;
    R_virt.col(1) = r2;
    R_virt.col(2) = r1.cross(r2);
    Eigen::Matrix3d R = R_virt_cam.transpose() * R_virt;
    Eigen::Vector3d t = R_virt_cam.transpose() * Eigen::Vector3d(z * c.x(), z * c.y(), z);
    for (int it = 0; it < 12; ++it) {
      Eigen::Matrix<double, 6, 6> JtJ = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> Jte = Eigen::Matrix<double, 6, 1>::Zero();
      bool valid = true;
      for (std::size_t i = 0; i < 4; ++i) {
        const Eigen::Vector3d rm = R * m[i];
        const Eigen::Vector3d p = rm + t;
        if (!(p.z() > 1e-6)) {
          valid = false;
          break;
        }
        const double iz = 1.0 / p.z();
        const Eigen::Vector2d e(p.x() * iz - q[i].x(), p.y() * iz - q[i].y());
        Eigen::Matrix<double, 2, 3> dp;
        dp << iz, 0.0, -p.x() * iz * iz, 0.0, iz, -p.y() * iz * iz;
        Eigen::Matrix3d skew;
        skew << 0.0, -rm.z(), rm.y(), rm.z(), 0.0, -rm.x(), -rm.y(), rm.x(), 0.0;
        Eigen::Matrix<double, 2, 6> J;
        J.leftCols<3>() = -dp * skew;  // d(exp(w) R m)/dw at w = 0 is -[R m]x
        J.rightCols<3>() = dp;
        JtJ += J.transpose() * J;
        Jte += J.transpose() * e;
      }
      if (!valid) break;
      JtJ.diagonal() *= 1.0 + 1e-9;
      const Eigen::Matrix<double, 6, 1> step = JtJ.ldlt().solve(-Jte);
      if (!step.allFinite()) break;
      const Eigen::Vector3d w = step.head<3>();
      const double wn = w.norm();
      if (wn > 1e-15) R = Eigen::AngleAxisd(wn, w / wn).toRotationMatrix() * R;
      t += step.tail<3>();
      if (wn < 1e-10 && step.tail<3>().norm() < 1e-10 * t.norm()) break;
    }
    // The residual of the final pose.
    double sum = 0.0;
    std::array<double, 4> depth{};
    bool valid = true;
    for (std::size_t i = 0; i < 4 && valid; ++i) {
      const Eigen::Vector3d p = R * m[i] + t;
      valid = p.z() > 1e-6;
      if (!valid) break;
      sum += (p.head<2>() / p.z() - q[i]).squaredNorm();
      depth[i] = p.z();
    }
    if (!valid || !std::isfinite(sum)) continue;
    const double rms = std::sqrt(0.25 * sum);
    if (rms < best.rms) {
      best.rms = rms;
      best.distance = t.norm();
      best.tilt = std::acos(std::min(1.0, std::abs(R.col(2).dot(t.normalized()))));
      best.depth = depth;
    }
  }
  return best;
}

}  // namespace vision::detail
