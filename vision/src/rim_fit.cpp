#include "vision/rim_fit.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace vision {

namespace {

constexpr int kMaxSamples = 512;

/// Two unit vectors spanning the plane orthogonal to n.
void tangent_basis(const Eigen::Vector3d& n, Eigen::Vector3d& t1, Eigen::Vector3d& t2) {
  const Eigen::Vector3d a = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  t1 = n.cross(a).normalized();
  t2 = n.cross(t1);
}

}  // namespace

RimFitter::RimFitter(const CameraModel& camera, const RimFitParams& params)
    : camera_(camera), params_(params) {
  if (!(params_.rim_radius_m > 0.0) || !(params_.rim_thickness_m > 0.0) || !(params_.square_side_m > 0.0)) {
    throw std::invalid_argument("RimFitter: rim_radius_m, rim_thickness_m and square_side_m must be > 0");
  }
  if (params_.rays < 8 || params_.rays > kMaxRays)
    throw std::invalid_argument("RimFitter: rays must be 8..256");
  if (!(params_.search_fraction > 0.0 && params_.search_fraction < 0.9)) {
    throw std::invalid_argument("RimFitter: search_fraction must be in (0, 0.9)");
  }
  const Eigen::Vector3d paint(params_.rim_bgr[0], params_.rim_bgr[1], params_.rim_bgr[2]);
  chroma_dir_ = paint - Eigen::Vector3d::Constant(paint.mean());
  if (chroma_dir_.norm() < 10.0)
    throw std::invalid_argument("RimFitter: rim_bgr is grey (no chroma to find it by)");
  chroma_dir_.normalize();
}

bool RimFitter::sample_rays(const cv::Mat& bgr, const ValvePose& leds) {
  n_ = 0;
  fit_.points = 0;
  const Eigen::Matrix3d& R = leds.R_cam_valve;
  const Eigen::Vector3d ex = R.col(0), ey = R.col(1), c0 = leds.position_cam;
  const double rr = params_.rim_radius_m, sf = params_.search_fraction;
  std::array<double, kMaxSamples> f{};
  std::array<bool, kMaxSamples> sat{};
  for (int k = 0; k < params_.rays; ++k) {
    const double th = 2.0 * M_PI * k / params_.rays;
    // The LEDs (at the model square's corners, pi/4 + k pi/2) sit on the spokes: their halos
    // and the spokes would bend the rim's profile there.
    if (std::abs(std::remainder(th - M_PI / 4, M_PI / 2)) < params_.led_exclusion_rad) continue;
    const Eigen::Vector3d dir = std::cos(th) * ex + std::sin(th) * ey;
    Eigen::Vector2d pin, pout;
    if (!camera_.project(c0 + rr * (1.0 - sf) * dir, pin) ||
        !camera_.project(c0 + rr * (1.0 + sf) * dir, pout)) {
      continue;
    }
    if (!camera_.contains(pin) || !camera_.contains(pout)) continue;
    const double len = (pout - pin).norm();
    const int m = std::clamp(static_cast<int>(std::ceil(len / 0.5)) + 1, 8, kMaxSamples);
    for (int j = 0; j < m; ++j) {
      const Eigen::Vector2d p = pin + (pout - pin) * (static_cast<double>(j) / (m - 1));
      const int u = std::clamp(static_cast<int>(std::lround(p.x())), 0, bgr.cols - 1);
      const int v = std::clamp(static_cast<int>(std::lround(p.y())), 0, bgr.rows - 1);
      const std::uint8_t* px = bgr.ptr<std::uint8_t>(v) + 3 * u;
      const Eigen::Vector3d c(px[0], px[1], px[2]);
      f[static_cast<std::size_t>(j)] = (c - Eigen::Vector3d::Constant(c.mean())).dot(chroma_dir_);
      sat[static_cast<std::size_t>(j)] = std::min({px[0], px[1], px[2]}) >= 250;
    }
    int jmax = 0;
    for (int j = 1; j < m; ++j) {
      if (f[static_cast<std::size_t>(j)] > f[static_cast<std::size_t>(jmax)]) jmax = j;
    }
    const double fmax = f[static_cast<std::size_t>(jmax)];
    if (fmax < params_.min_chroma) continue;
    const double ends = 0.5 * (f[0] + f[static_cast<std::size_t>(m - 1)]);
    const double thr = 0.5 * (fmax + std::max(0.0, ends));
    int jl = jmax, jr = jmax;
    while (jl > 0 && f[static_cast<std::size_t>(jl - 1)] > thr) --jl;
    while (jr < m - 1 && f[static_cast<std::size_t>(jr + 1)] > thr) ++jr;
    if (jl == 0 || jr == m - 1) continue;  // not bounded on the segment: not the rim alone
    bool glare = false;
    for (int j = jl - 1; j <= jr + 1; ++j) glare = glare || sat[static_cast<std::size_t>(j)];
    if (glare) continue;
    // Half-maximum crossings, interpolated between samples.
    const double fl0 = f[static_cast<std::size_t>(jl - 1)], fl1 = f[static_cast<std::size_t>(jl)];
    const double fr0 = f[static_cast<std::size_t>(jr)], fr1 = f[static_cast<std::size_t>(jr + 1)];
    const double s_in = (jl - 1) + (thr - fl0) / std::max(1e-9, fl1 - fl0);
    const double s_out = jr + (fr0 - thr) / std::max(1e-9, fr0 - fr1);
    const double px_per_sample = len / (m - 1);
    const double width_px = (s_out - s_in) * px_per_sample;
    const double expected_px = len * params_.rim_thickness_m / (2.0 * sf * rr);
    if (width_px > 2.5 * expected_px + 2.0 || width_px < 0.3 * expected_px) continue;
    const Eigen::Vector2d mid = pin + (pout - pin) * (0.5 * (s_in + s_out) / (m - 1));
    const Eigen::Vector2d nrm = camera_.normalize(mid);
    ray_[static_cast<std::size_t>(n_)] = Eigen::Vector3d(nrm.x(), nrm.y(), 1.0);
    ++n_;
  }
  fit_.points = n_;
  return n_ >= params_.min_points;
}

bool RimFitter::fit_circle(Eigen::Vector3d& c, Eigen::Vector3d& n) {
  const double rr = params_.rim_radius_m;
  auto residual = [&](const Eigen::Vector3d& cc, const Eigen::Vector3d& nn, int i) {
    const Eigen::Vector3d& d = ray_[static_cast<std::size_t>(i)];
    const double den = nn.dot(d);
    if (std::abs(den) < 1e-9) return 1.0;
    const Eigen::Vector3d X = d * (nn.dot(cc) / den);
    return (X - cc).norm() - rr;
  };
  for (int it = 0; it < 20; ++it) {
    Eigen::Vector3d t1, t2;
    tangent_basis(n, t1, t2);
    Eigen::Matrix<double, 5, 5> JtJ = Eigen::Matrix<double, 5, 5>::Zero();
    Eigen::Matrix<double, 5, 1> Jtr = Eigen::Matrix<double, 5, 1>::Zero();
    constexpr double h = 1e-7;
    for (int i = 0; i < n_; ++i) {
      if (!keep_[static_cast<std::size_t>(i)]) continue;
      const double r0 = residual(c, n, i);
      Eigen::Matrix<double, 5, 1> J;
      for (int a = 0; a < 3; ++a) {
        Eigen::Vector3d cp = c;
        cp(a) += h;
        J(a) = (residual(cp, n, i) - r0) / h;
      }
      J(3) = (residual(c, (n + h * t1).normalized(), i) - r0) / h;
      J(4) = (residual(c, (n + h * t2).normalized(), i) - r0) / h;
      JtJ += J * J.transpose();
      Jtr += J * r0;
    }
    JtJ.diagonal().array() += 1e-12 + 1e-6 * JtJ.diagonal().array();
    const Eigen::Matrix<double, 5, 1> step = JtJ.ldlt().solve(-Jtr);
    if (!step.allFinite()) return false;
    c += step.head<3>();
    n = (n + step(3) * t1 + step(4) * t2).normalized();
    if (step.norm() < 1e-9) break;
  }
  return c.allFinite() && n.allFinite();
}

bool RimFitter::refine(const cv::Mat& bgr, const ValvePose& leds,
                       const std::array<Eigen::Vector2d, 4>& led_px, ValvePose& out) {
  out = leds;
  fit_ = RimFit{};
  if (!leds.valid || bgr.empty() || bgr.type() != CV_8UC3 || bgr.cols != camera_.width ||
      bgr.rows != camera_.height) {
    return false;
  }
  if (!sample_rays(bgr, leds)) return false;
  Eigen::Vector3d c = leds.position_cam, n = leds.normal_cam;
  for (int i = 0; i < n_; ++i) keep_[static_cast<std::size_t>(i)] = true;
  if (!fit_circle(c, n)) return false;
  // One robust pass: drop points beyond 3 sigma (MAD) of the first fit, refit.
  std::array<double, kMaxRays> res{}, absres{};
  for (int i = 0; i < n_; ++i) {
    const Eigen::Vector3d& d = ray_[static_cast<std::size_t>(i)];
    const Eigen::Vector3d X = d * (n.dot(c) / n.dot(d));
    res[static_cast<std::size_t>(i)] = (X - c).norm() - params_.rim_radius_m;
    absres[static_cast<std::size_t>(i)] = std::abs(res[static_cast<std::size_t>(i)]);
  }
  std::nth_element(absres.begin(), absres.begin() + n_ / 2, absres.begin() + n_);
  const double sigma = 1.4826 * absres[static_cast<std::size_t>(n_ / 2)];
  const double gate = std::max(3.0 * sigma, 0.0005);
  int kept = 0;
  for (int i = 0; i < n_; ++i) {
    keep_[static_cast<std::size_t>(i)] = std::abs(res[static_cast<std::size_t>(i)]) <= gate;
    kept += keep_[static_cast<std::size_t>(i)] ? 1 : 0;
  }
  if (kept < params_.min_points || !fit_circle(c, n)) return false;
  if (n.dot(c) > 0.0) n = -n;  // eta toward the camera
  double ss = 0.0;
  // The kept points must surround the centre (at least three of the four arcs between LEDs),
  // or the tilt about the missing side is not fixed.
  std::array<int, 4> arc{};
  Eigen::Vector3d t1 = leds.R_cam_valve.col(0) - n * n.dot(leds.R_cam_valve.col(0));
  t1.normalize();
  const Eigen::Vector3d t2 = n.cross(t1);
  for (int i = 0; i < n_; ++i) {
    if (!keep_[static_cast<std::size_t>(i)]) continue;
    const Eigen::Vector3d& d = ray_[static_cast<std::size_t>(i)];
    const Eigen::Vector3d X = d * (n.dot(c) / n.dot(d)) - c;
    const double e = X.norm() - params_.rim_radius_m;
    ss += e * e;
    const double a = std::atan2(X.dot(t2), X.dot(t1)) + 2.0 * M_PI;
    ++arc[static_cast<std::size_t>(static_cast<int>(std::floor(a / (M_PI / 2))) % 4)];
  }
  int arcs = 0;
  for (int a : arc) arcs += a >= 2 ? 1 : 0;
  fit_.inliers = kept;
  fit_.rms_m = std::sqrt(ss / kept);
  fit_.centre_cam = c;
  fit_.normal_cam = n;
  const double dn = std::acos(std::clamp(n.dot(leds.normal_cam), -1.0, 1.0));
  if (arcs < 3 || fit_.rms_m > params_.max_rms_m || dn > params_.max_normal_change_rad ||
      (c - leds.position_cam).norm() > params_.max_centre_change_m) {
    return false;
  }
  // Roll: each LED's ray cut by the LEDs' plane gives its angle about the centre; minus its
  // model angle (TL, TR, BR, BL at 3pi/4, pi/4, -pi/4, -3pi/4 from the square's x axis) each
  // is an estimate of the x axis' angle from t1. Their circular mean is the roll.
  static constexpr std::array<double, 4> kModel{0.75 * M_PI, 0.25 * M_PI, -0.25 * M_PI, -0.75 * M_PI};
  const Eigen::Vector3d c_led = c + params_.led_front_m * n;
  double sx = 0.0, sy = 0.0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d q = camera_.normalize(led_px[static_cast<std::size_t>(i)]);
    const Eigen::Vector3d d(q.x(), q.y(), 1.0);
    const double den = n.dot(d);
    if (std::abs(den) < 1e-9) return false;
    const Eigen::Vector3d X = d * (n.dot(c_led) / den) - c_led;
    const double a = std::atan2(X.dot(t2), X.dot(t1)) - kModel[static_cast<std::size_t>(i)];
    sx += std::cos(a);
    sy += std::sin(a);
  }
  if (std::hypot(sx, sy) < 2.0) return false;  // the four disagree: not the LEDs' square
  const double psi = std::atan2(sy, sx);
  const Eigen::Vector3d x_axis = std::cos(psi) * t1 + std::sin(psi) * t2;
  t1 = x_axis;
  const Eigen::Vector3d y_axis = n.cross(t1);
  fit_.ok = true;
  Eigen::Matrix3d Rf;
  Rf.col(0) = t1;
  Rf.col(1) = y_axis;
  Rf.col(2) = n;
  out.R_cam_valve = Rf;
  out.position_cam = c;
  out.from_rim = true;
  complete_angles(out, params_.square_side_m);
  return true;
}

}  // namespace vision
