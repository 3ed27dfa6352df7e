#include "fsm/sample_filter.hpp"

#include <cmath>

namespace fsm {

bool SampleFilter::add(const HandView& v) noexcept {
  if (size_ == kCapacity) return false;
  samples_[size_++] = v;
  return true;
}

namespace {

// The channels the 2-sigma test looks at: position and the two normal angles.
constexpr int kChannels = 5;

void channels(const HandView& v, double (&c)[kChannels]) noexcept {
  c[0] = v.p_base.x();
  c[1] = v.p_base.y();
  c[2] = v.p_base.z();
  c[3] = v.alpha;
  c[4] = v.beta;
}

}  // namespace

ValveEstimate SampleFilter::result(double gate_rad, double sigmas, int min_kept,
                                   int spoke_count) const noexcept {
  ValveEstimate out;
  std::array<bool, kCapacity> keep{};
  int kept = 0;
  for (int i = 0; i < size_; ++i) {
    const HandView& s = samples_[i];
    keep[i] = s.has_pose && std::abs(s.alpha) <= gate_rad && std::abs(s.beta) <= gate_rad &&
              s.p_base.allFinite() && s.n_base.allFinite();
    kept += keep[i] ? 1 : 0;
  }
  if (kept < min_kept || kept == 0) return out;

  // First mean and standard deviation per channel.
  double mean[kChannels] = {};
  double var[kChannels] = {};
  for (int i = 0; i < size_; ++i) {
    if (!keep[i]) continue;
    double c[kChannels];
    channels(samples_[i], c);
    for (int k = 0; k < kChannels; ++k) mean[k] += c[k] / kept;
  }
  for (int i = 0; i < size_; ++i) {
    if (!keep[i]) continue;
    double c[kChannels];
    channels(samples_[i], c);
    for (int k = 0; k < kChannels; ++k) var[k] += (c[k] - mean[k]) * (c[k] - mean[k]) / kept;
  }
  // Drop samples beyond `sigmas` standard deviations in any channel.
  int kept2 = 0;
  for (int i = 0; i < size_; ++i) {
    if (!keep[i]) continue;
    double c[kChannels];
    channels(samples_[i], c);
    for (int k = 0; k < kChannels; ++k) {
      const double sd = std::sqrt(var[k]);
      if (sd > 0.0 && std::abs(c[k] - mean[k]) > sigmas * sd) keep[i] = false;
    }
    kept2 += keep[i] ? 1 : 0;
  }
  if (kept2 < min_kept || kept2 == 0) return out;

  // Second mean. The LED direction is known only modulo the wheel's symmetry (2 pi / spokes):
  // average it as a circular mean of spokes * angle in the wheel plane.
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  double alpha = 0.0, beta = 0.0, phi = 0.0;
  for (int i = 0; i < size_; ++i) {
    if (!keep[i]) continue;
    p += samples_[i].p_base;
    n += samples_[i].n_base.normalized();
    alpha += samples_[i].alpha;
    beta += samples_[i].beta;
    phi += samples_[i].phi;
  }
  p /= kept2;
  n.normalize();
  const int m = spoke_count > 0 ? spoke_count : 4;
  const Eigen::Vector3d ref = n.unitOrthogonal();
  const Eigen::Vector3d ref2 = n.cross(ref);
  double cs = 0.0, sn = 0.0;
  for (int i = 0; i < size_; ++i) {
    if (!keep[i]) continue;
    const Eigen::Vector3d& l = samples_[i].led_base;
    const double a = std::atan2(l.dot(ref2), l.dot(ref));
    cs += std::cos(m * a);
    sn += std::sin(m * a);
  }
  const double a = std::atan2(sn, cs) / m;
  out.valid = true;
  out.p_base = p;
  out.n_base = n;
  out.led_base = std::cos(a) * ref + std::sin(a) * ref2;
  out.alpha = alpha / kept2;
  out.beta = beta / kept2;
  out.phi = phi / kept2;
  out.samples_used = kept2;
  return out;
}

}  // namespace fsm
