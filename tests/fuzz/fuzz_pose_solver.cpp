// The pose solver (vision/, sec. 3.2, the P4P of the LEDs' square) on arbitrary points: raw
// doubles (NaN, inf, huge), or pixels near the image (duplicates, colinear, any order), either
// method, with or without a previous pose or a prior normal. It must return false, or true with
// a finite pose whose rotation is a rotation; never crash, never NaN as success.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include <Eigen/Core>
#include <Eigen/LU>

#include "fuzz_input.hpp"
#include "vision/pose_estimator.hpp"

namespace {

double coordinate(fuzz::FuzzInput& in, std::uint8_t how) {
  switch (how % 4) {
    case 0:
      return in.take<double>();  // any bits
    case 1:
      return 0.05 * in.take<std::int16_t>() + 640.0;  // near the image, sub-pixel
    case 2:
      return static_cast<double>(in.byte() % 8) * 100;  // coarse: duplicates, colinear
    default:
      return in.take<float>();
  }
}

bool finite(const vision::ValvePose& p) {
  return p.R_cam_valve.allFinite() && p.position_cam.allFinite() && p.normal_cam.allFinite() &&
         std::isfinite(p.distance_m) && std::isfinite(p.alpha_rad) && std::isfinite(p.beta_rad) &&
         std::isfinite(p.gamma_rad) && std::isfinite(p.phi_rad) && std::isfinite(p.reprojection_px);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::FuzzInput in(data, size);
  const std::uint8_t flags = in.byte();
  vision::CameraModel camera;
  if (flags & 0x01) camera.distortion = {-0.25, 0.07, 0.0005, -0.0005, -0.01};
  vision::PoseEstimatorParams params;
  params.method = (flags & 0x02) ? vision::PoseMethod::kCoplanarPosit : vision::PoseMethod::kIppeSquare;
  params.refine = (flags & 0x04) == 0;
  params.virtual_camera = (flags & 0x08) == 0;
  if (flags & 0x10) params.max_reprojection_px = 1e9;  // no fit too bad: the solver's answer itself
  const vision::PoseEstimator solver(camera, params);

  std::array<Eigen::Vector2d, 4> px;
  const std::uint8_t how = in.byte();
  for (int i = 0; i < 4; ++i) {
    const std::uint8_t h = static_cast<std::uint8_t>(how >> (2 * i));
    px[i].x() = coordinate(in, h);
    px[i].y() = coordinate(in, h);
  }
  vision::ValvePose previous;
  const vision::ValvePose* prev = nullptr;
  if (flags & 0x20) {
    previous.valid = true;
    previous.normal_cam = Eigen::Vector3d(in.take<double>(), in.take<double>(), in.take<double>());
    previous.position_cam = Eigen::Vector3d(in.take<float>(), in.take<float>(), in.take<float>());
    prev = &previous;
  }
  Eigen::Vector3d prior;
  const Eigen::Vector3d* prior_ptr = nullptr;
  if (flags & 0x40) {
    prior = Eigen::Vector3d(in.take<float>(), in.take<float>(), in.take<float>());
    prior_ptr = &prior;
  }

  vision::ValvePose pose;
  const bool ok = solver.estimate(px, pose, prev, prior_ptr);
  FUZZ_CHECK(ok == pose.valid);
  if (ok) {
    if (!finite(pose)) {
      std::fprintf(stderr, "t %g %g %g  n %g %g %g  d %g  a %g b %g g %g p %g  err %g\n",
                   pose.position_cam.x(), pose.position_cam.y(), pose.position_cam.z(), pose.normal_cam.x(),
                   pose.normal_cam.y(), pose.normal_cam.z(), pose.distance_m, pose.alpha_rad, pose.beta_rad,
                   pose.gamma_rad, pose.phi_rad, pose.reprojection_px);
    }
    FUZZ_CHECK(finite(pose));
    FUZZ_CHECK((pose.R_cam_valve.transpose() * pose.R_cam_valve - Eigen::Matrix3d::Identity()).norm() < 1e-6);
    FUZZ_CHECK(std::abs(pose.R_cam_valve.determinant() - 1.0) < 1e-6);
    FUZZ_CHECK(pose.distance_m > 0.0);
  }
  return 0;
}
