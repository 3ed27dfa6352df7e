#include "fsm/normal_vote.hpp"

#include <algorithm>
#include <cmath>

namespace fsm {

namespace {

double angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) noexcept {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

Eigen::Vector3d NormalVote::mirror_about(const Eigen::Vector3d& n, const Eigen::Vector3d& ray) noexcept {
  const double len = ray.norm();
  if (!(len > 1e-9)) return n;
  const Eigen::Vector3d v = ray / len;
  return (2.0 * n.dot(v) * v - n).normalized();  // a half turn about the line of sight
}

void NormalVote::add(const Eigen::Vector3d& n, const Eigen::Vector3d& mirror) noexcept {
  if (!n.allFinite() || !mirror.allFinite()) return;
  if (views_ == 0) {
    h_ = {n, mirror};
    cost_ = {0.0, 0.0};
    views_ = 1;
    return;
  }
  ++views_;
  // A running mean over the first views, then a slow one (the estimate may drift a little as
  // the camera closes in).
  const double gain = std::max(1.0 / views_, 0.05);
  for (int k = 0; k < 2; ++k) {
    const double a = angle(h_[k], n), b = angle(h_[k], mirror);
    const Eigen::Vector3d& nearer = a <= b ? n : mirror;
    cost_[k] += std::min(a, b) * std::min(a, b);
    h_[k] = ((1.0 - gain) * h_[k] + gain * nearer).normalized();
  }
}

const Eigen::Vector3d& NormalVote::choose(const Eigen::Vector3d& n,
                                          const Eigen::Vector3d& mirror) const noexcept {
  if (views_ == 0) return n;
  const Eigen::Vector3d& h = cost_[0] <= cost_[1] ? h_[0] : h_[1];
  return angle(h, n) <= angle(h, mirror) ? n : mirror;
}

}  // namespace fsm
