#include "sim/model_errors.hpp"

#include <random>

#include <Eigen/Geometry>

namespace sim {

namespace {

Eigen::Matrix3d rpy_matrix(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// URDF rpy of R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Vector3d matrix_rpy(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d ypr = R.eulerAngles(2, 1, 0);
  return {ypr.z(), ypr.y(), ypr.x()};
}

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double operator()(double sigma) { return sigma > 0.0 ? sigma * normal_(rng_) : 0.0; }
  Eigen::Vector3d vec(double sigma) { return {(*this)(sigma), (*this)(sigma), (*this)(sigma)}; }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

void perturb_mount(kinematics::Origin& o, const ModelErrors& e, Draw& draw) {
  o.xyz += draw.vec(e.camera_position);
  const Eigen::Vector3d w = draw.vec(e.camera_rotation);
  if (w.norm() > 0.0) o.rpy = matrix_rpy(rpy_matrix(o.rpy) * Eigen::AngleAxisd(w.norm(), w.normalized()));
}

}  // namespace

kinematics::RobotDescription perturb_description(const kinematics::RobotDescription& nominal,
                                                 const ModelErrors& errors, std::uint64_t seed) {
  kinematics::RobotDescription out = nominal;
  if (errors.zero()) return out;
  Draw draw(seed ^ 0x6d6f64656cULL);
  for (auto& arm : out.arms) {
    for (auto& j : arm.joints) {
      j.origin.xyz += draw.vec(errors.link_length);
      const double d = draw(errors.joint_offset);
      // A zero offset d: the true joint turns by q + d when the encoder reads q.
      if (d != 0.0) j.origin.rpy = matrix_rpy(rpy_matrix(j.origin.rpy) * Eigen::AngleAxisd(d, j.axis));
    }
    perturb_mount(arm.hand_to_camera, errors, draw);
  }
  const double dh = draw(errors.head_pan_offset);
  if (dh != 0.0) {
    out.head.pan.origin.rpy =
        matrix_rpy(rpy_matrix(out.head.pan.origin.rpy) * Eigen::AngleAxisd(dh, out.head.pan.axis));
  }
  perturb_mount(out.head.head_to_camera, errors, draw);
  return out;
}

}  // namespace sim
