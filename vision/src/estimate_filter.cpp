#include "vision/estimate_filter.hpp"

#include <cmath>
#include <complex>

namespace vision {

namespace {

constexpr int kDims = 6;  // x y z alpha beta phi
constexpr double kPhiPeriod = M_PI / 2;

// phi of eq. (3) lives on a pi/2 circle: fold a difference into (-pi/4, pi/4].
double wrap_phi(double d) {
  return std::remainder(d, kPhiPeriod);
}

}  // namespace

bool EstimateFilter::add(const ValvePose& p) {
  if (!p.valid || n_ >= kCapacity) return false;
  s_[static_cast<std::size_t>(n_++)] =
      Sample{p.position_cam, p.normal_cam, p.alpha_rad, p.beta_rad, p.phi_rad};
  return true;
}

FilteredEstimate EstimateFilter::result() const {
  FilteredEstimate r;
  std::array<bool, kCapacity> keep{};
  int kept = 0;
  for (int i = 0; i < n_; ++i) {
    const Sample& s = s_[static_cast<std::size_t>(i)];
    keep[static_cast<std::size_t>(i)] = std::abs(s.alpha) <= gate_ && std::abs(s.beta) <= gate_;
    if (keep[static_cast<std::size_t>(i)]) ++kept;
  }
  r.gated = n_ - kept;
  if (kept == 0) return r;

  auto value = [](const Sample& s, int d) {
    switch (d) {
      case 0:
        return s.p.x();
      case 1:
        return s.p.y();
      case 2:
        return s.p.z();
      case 3:
        return s.alpha;
      case 4:
        return s.beta;
      default:
        return s.phi;
    }
  };
  auto means = [&](std::array<double, kDims>& m) {
    m.fill(0.0);
    std::complex<double> phi_sum(0.0, 0.0);
    int c = 0;
    for (int i = 0; i < n_; ++i) {
      if (!keep[static_cast<std::size_t>(i)]) continue;
      const Sample& s = s_[static_cast<std::size_t>(i)];
      for (int d = 0; d < kDims - 1; ++d) m[d] += value(s, d);
      phi_sum += std::polar(1.0, s.phi * (2 * M_PI / kPhiPeriod));
      ++c;
    }
    for (int d = 0; d < kDims - 1; ++d) m[d] /= c;
    m[kDims - 1] = std::arg(phi_sum) * (kPhiPeriod / (2 * M_PI));
    return c;
  };

  std::array<double, kDims> mean;
  means(mean);
  // Standard deviations about the first mean.
  std::array<double, kDims> sd{};
  for (int i = 0; i < n_; ++i) {
    if (!keep[static_cast<std::size_t>(i)]) continue;
    for (int d = 0; d < kDims; ++d) {
      double diff = value(s_[static_cast<std::size_t>(i)], d) - mean[d];
      if (d == kDims - 1) diff = wrap_phi(diff);
      sd[d] += diff * diff;
    }
  }
  for (double& v : sd) v = std::sqrt(v / kept);
  int dropped = 0;
  for (int i = 0; i < n_; ++i) {
    if (!keep[static_cast<std::size_t>(i)]) continue;
    for (int d = 0; d < kDims; ++d) {
      double diff = value(s_[static_cast<std::size_t>(i)], d) - mean[d];
      if (d == kDims - 1) diff = wrap_phi(diff);
      if (sd[d] > 0.0 && std::abs(diff) > sigmas_ * sd[d]) {
        keep[static_cast<std::size_t>(i)] = false;
        ++dropped;
        break;
      }
    }
  }
  if (dropped == kept) {  // everything "beyond" (cannot happen for sigmas >= 1): keep the first mean
    dropped = 0;
    for (int i = 0; i < n_; ++i) {
      const Sample& s = s_[static_cast<std::size_t>(i)];
      keep[static_cast<std::size_t>(i)] = std::abs(s.alpha) <= gate_ && std::abs(s.beta) <= gate_;
    }
  }
  r.outliers = dropped;
  r.used = means(mean);
  r.position_cam = Eigen::Vector3d(mean[0], mean[1], mean[2]);
  r.alpha_rad = mean[3];
  r.beta_rad = mean[4];
  r.phi_rad = mean[5];
  Eigen::Vector3d nsum = Eigen::Vector3d::Zero();
  Eigen::Vector3d var = Eigen::Vector3d::Zero();
  for (int i = 0; i < n_; ++i) {
    if (!keep[static_cast<std::size_t>(i)]) continue;
    nsum += s_[static_cast<std::size_t>(i)].n;
    var += (s_[static_cast<std::size_t>(i)].p - r.position_cam).cwiseAbs2();
  }
  r.normal_cam = nsum.norm() > 0 ? nsum.normalized() : Eigen::Vector3d(-Eigen::Vector3d::UnitZ());
  r.position_sigma = (var / r.used).cwiseSqrt();
  r.distance_m = r.position_cam.norm();
  r.valid = true;
  return r;
}

}  // namespace vision
