#include "vision/pose_estimator.hpp"

#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>

namespace vision {

PoseEstimator::PoseEstimator(const CameraModel& camera, const PoseEstimatorParams& params)
    : camera_(camera), params_(params) {
  if (!(params_.square_side_m > 0.0)) throw std::invalid_argument("PoseEstimator: square_side_m must be > 0");
  const double h = 0.5 * params_.square_side_m;
  model_ = {Eigen::Vector3d(-h, h, 0), Eigen::Vector3d(h, h, 0), Eigen::Vector3d(h, -h, 0),
            Eigen::Vector3d(-h, -h, 0)};
}

namespace {

// In front of the camera, and every number finite: with points far outside the image, POSIT
// and IPPE can return a NaN translation component beside a finite depth (fuzz_pose_solver:
// an unprojectable pose, its error the old 1e9 sentinel, passed a loose max_reprojection_px).
template <class C>
bool usable(const C& c) {
  return c.t.z() > 0.0 && c.R.allFinite() && c.t.allFinite() && std::isfinite(c.err);
}

bool finite(const ValvePose& p) {
  return p.R_cam_valve.allFinite() && p.position_cam.allFinite() && p.normal_cam.allFinite() &&
         std::isfinite(p.distance_m) && std::isfinite(p.alpha_rad) && std::isfinite(p.beta_rad) &&
         std::isfinite(p.gamma_rad) && std::isfinite(p.phi_rad) && std::isfinite(p.reprojection_px);
}

}  // namespace

double PoseEstimator::rms_reprojection(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                       const std::array<Eigen::Vector2d, 4>& px) const {
  double s = 0.0;
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector2d q;
    if (!camera_.project(R * model_[i] + t, q)) return std::numeric_limits<double>::infinity();
    s += (q - px[i]).squaredNorm();
  }
  return std::sqrt(s / 4.0);
}

void PoseEstimator::ippe(const std::array<Eigen::Vector2d, 4>& px, Candidate& a, Candidate& b) const {
  std::array<cv::Point3d, 4> obj;
  std::array<cv::Point2d, 4> img;
  for (int i = 0; i < 4; ++i) {
    obj[i] = cv::Point3d(model_[i].x(), model_[i].y(), 0.0);
    const Eigen::Vector2d n = camera_.normalize(px[i]);  // undistort once; then K = I
    img[i] = cv::Point2d(n.x(), n.y());
  }
  const cv::Matx33d K = cv::Matx33d::eye();
  std::vector<cv::Mat> rvecs, tvecs;
  int count = 0;
  try {
    count = cv::solvePnPGeneric(obj, img, K, cv::noArray(), rvecs, tvecs, false, cv::SOLVEPNP_IPPE_SQUARE);
  } catch (const cv::Exception&) {
    count = 0;
  }
  Candidate* out[2] = {&a, &b};
  for (int s = 0; s < std::min(count, 2); ++s) {
    cv::Mat rvec = rvecs[static_cast<std::size_t>(s)], tvec = tvecs[static_cast<std::size_t>(s)];
    if (params_.refine) {
      try {
        cv::solvePnPRefineLM(obj, img, K, cv::noArray(), rvec, tvec);
      } catch (const cv::Exception&) {
      }
    }
    cv::Matx33d Rm;
    cv::Rodrigues(rvec, Rm);
    Candidate& c = *out[s];
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) c.R(r, k) = Rm(r, k);
      c.t(r) = tvec.at<double>(r);
    }
    c.err = rms_reprojection(c.R, c.t, px);
    c.ok = usable(c);
  }
}

void PoseEstimator::posit(const std::array<Eigen::Vector2d, 4>& px, Candidate& ca, Candidate& cb) const {
  // Normalized image points, optionally seen from a virtual camera looking at their centroid.
  std::array<Eigen::Vector2d, 4> x;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 4> rays;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d n = camera_.normalize(px[i]);
    rays[i] = Eigen::Vector3d(n.x(), n.y(), 1.0);
    mean += rays[i].normalized();
  }
  Eigen::Matrix3d Rv = Eigen::Matrix3d::Identity();
  if (params_.virtual_camera) {
    Rv = Eigen::Quaterniond::FromTwoVectors(mean.normalized(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d r = Rv * rays[i];
    x[i] = Eigen::Vector2d(r.x() / r.z(), r.y() / r.z());
  }
  // Coplanar POSIT (Oberkampf, DeMenthon, Davis 1996): A's rows are M0Mi; B its pseudo-inverse;
  // u the object plane's unit normal.
  Eigen::Matrix3d A;
  for (int i = 1; i < 4; ++i) A.row(i - 1) = (model_[i] - model_[0]).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d sv = svd.singularValues();
  Eigen::Matrix3d Sinv = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) Sinv(i, i) = sv(i) > 1e-9 * sv(0) ? 1.0 / sv(i) : 0.0;
  const Eigen::Matrix3d B = svd.matrixV() * Sinv * svd.matrixU().transpose();
  const Eigen::Vector3d u = (model_[1] - model_[0]).cross(model_[3] - model_[0]).normalized();

  struct Sol {
    Eigen::Matrix3d R;
    Eigen::Vector3d T;  // camera position of M0
    double err;
    bool ok;
  };
  auto image_error = [&](const Eigen::Matrix3d& R, const Eigen::Vector3d& T) {
    double e = 0.0;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d p = R * (model_[i] - model_[0]) + T;
      if (p.z() <= 1e-9) return 1e9;
      e += (Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()) - x[i]).squaredNorm();
    }
    return e;
  };
  // One POSIT step from the current epsilons: the two poses of the coplanar ambiguity.
  auto step = [&](const std::array<double, 4>& eps, Sol out[2]) {
    Eigen::Vector3d xp, yp;
    for (int i = 1; i < 4; ++i) {
      xp(i - 1) = x[i].x() * (1.0 + eps[i]) - x[0].x();
      yp(i - 1) = x[i].y() * (1.0 + eps[i]) - x[0].y();
    }
    const Eigen::Vector3d I0 = B * xp, J0 = B * yp;
    const std::complex<double> C(J0.squaredNorm() - I0.squaredNorm(), -2.0 * I0.dot(J0));
    const std::complex<double> q = std::sqrt(C);
    for (int s = 0; s < 2; ++s) {
      const double sign = s == 0 ? 1.0 : -1.0;
      const Eigen::Vector3d I = I0 + sign * q.real() * u, J = J0 + sign * q.imag() * u;
      const double ni = I.norm(), nj = J.norm();
      Sol& o = out[s];
      o.ok = ni > 1e-12 && nj > 1e-12;
      if (!o.ok) {
        o.err = 1e9;
        continue;
      }
      const double scale = std::sqrt(ni * nj);
      const Eigen::Vector3d iv = I / ni;
      Eigen::Vector3d kv = iv.cross(J / nj).normalized();
      const Eigen::Vector3d jv = kv.cross(iv);
      o.R.row(0) = iv.transpose();
      o.R.row(1) = jv.transpose();
      o.R.row(2) = kv.transpose();
      const double Z0 = 1.0 / scale;
      o.T = Eigen::Vector3d(x[0].x() * Z0, x[0].y() * Z0, Z0);
      o.err = image_error(o.R, o.T);
    }
  };
  auto epsilons = [&](const Sol& s, std::array<double, 4>& eps) {
    const Eigen::Vector3d k = s.R.row(2).transpose();
    for (int i = 0; i < 4; ++i) eps[i] = k.dot(model_[i] - model_[0]) / s.T.z();
  };

  Sol first[2];
  std::array<double, 4> eps0{0, 0, 0, 0};
  step(eps0, first);
  Sol final_sol[2];
  for (int b = 0; b < 2; ++b) {
    // Near a frontal view the coplanar iteration is repelled from the true pose (lambda, mu
    // grow like the square root of the residual), so the best pose seen is kept, not the last.
    Sol cur = first[b];
    Sol best_sol = cur;
    for (int it = 0; it < params_.posit_iterations && cur.ok; ++it) {
      std::array<double, 4> eps;
      epsilons(cur, eps);
      Sol next[2];
      step(eps, next);
      const Sol& pick = (next[0].ok && next[0].err <= next[1].err) || !next[1].ok ? next[0] : next[1];
      if (!pick.ok) break;
      const double change = (pick.T - cur.T).norm() + (pick.R - cur.R).norm();
      cur = pick;
      if (cur.err < best_sol.err) best_sol = cur;
      if (change < 1e-12 || best_sol.err < 1e-20) break;
    }
    final_sol[b] = best_sol;
  }
  Candidate* out[2] = {&ca, &cb};
  for (int b = 0; b < 2; ++b) {
    Candidate& c = *out[b];
    if (!final_sol[b].ok) continue;
    // Back to the real camera; translation of the square's centre instead of M0.
    c.R = Rv.transpose() * final_sol[b].R;
    const Eigen::Vector3d T = Rv.transpose() * final_sol[b].T;
    c.t = T - c.R * model_[0];
    c.err = rms_reprojection(c.R, c.t, px);
    c.ok = usable(c);
  }
}

bool PoseEstimator::estimate(const std::array<Eigen::Vector2d, 4>& px, ValvePose& out,
                             const ValvePose* previous, const Eigen::Vector3d* prior_normal_cam) const {
  out = ValvePose{};
  for (const auto& p : px) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return false;
  }
  Candidate a, b;
  if (params_.method == PoseMethod::kIppeSquare) {
    ippe(px, a, b);
    // IPPE degenerates on an exactly fronto-parallel, centred square; POSIT does not.
    const double best = std::min(a.ok ? a.err : 1e9, b.ok ? b.err : 1e9);
    if (best > params_.max_reprojection_px) {
      Candidate c, d;
      posit(px, c, d);
      if (std::min(c.ok ? c.err : 1e9, d.ok ? d.err : 1e9) < best) {
        a = c;
        b = d;
      }
    }
  } else {
    posit(px, a, b);
  }
  // Physically the LEDs face the camera: eta = R z must point back toward it.
  for (Candidate* c : {&a, &b}) {
    if (c->ok && c->R.col(2).dot(-c->t) <= 0.0) c->ok = false;
  }
  if (!a.ok && !b.ok) return false;
  if (!a.ok || (b.ok && b.err < a.err)) std::swap(a, b);
  const Candidate* pick = &a;
  if (b.ok && b.err - a.err <= std::max(params_.ambiguity_px, (params_.ambiguity_ratio - 1.0) * a.err)) {
    out.ambiguous = true;
    Eigen::Vector3d want = Eigen::Vector3d::Zero();
    if (previous != nullptr && previous->valid) {
      want = previous->normal_cam;
    } else if (prior_normal_cam != nullptr) {
      want = prior_normal_cam->normalized();
    }
    if (b.R.col(2).dot(want) > a.R.col(2).dot(want)) pick = &b;
  }
  out.R_cam_valve = pick->R;
  out.normal_cam = pick->R.col(2).normalized();
  out.position_cam = pick->t - params_.led_front_m * out.normal_cam;
  out.reprojection_px = pick->err;
  complete_angles(out, params_.square_side_m);
  // finite(): |t| overflows to inf for a finite but huge t.
  out.valid = pick->err <= params_.max_reprojection_px && finite(out);
  return out.valid;
}

}  // namespace vision
