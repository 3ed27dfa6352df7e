#pragma once
/// fsm::NormalVote: which of the two normals a view of the four LEDs (and of the rim) allows is
/// the wheel's. A planar square seen from 0.3 m with LEDs placed by hand fits both solutions of
/// the two-fold ambiguity of sec. 3.2 almost equally well: they are mirror images about the
/// line of sight, so one view cannot tell them apart (a wrong pick tilts the approach by twice
/// the view's obliquity). The wheel's normal is fixed in the base frame while the mirror moves
/// with the camera: over the views of steps 2-4 only the true normal stays consistent. Each
/// hypothesis is the running mean of the nearer candidate of every view; its cost the sum of
/// squared angles to it. Pure, fixed-size, RT-safe.

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fsm {

class NormalVote {
 public:
  void reset() noexcept { views_ = 0; }

  /// A view: the estimator's normal and its mirror about the line of sight (base frame, unit).
  void add(const Eigen::Vector3d& n, const Eigen::Vector3d& mirror) noexcept;

  /// Of a view's two normals, the one nearer the hypothesis the views so far agree with; the
  /// estimator's own before any view.
  const Eigen::Vector3d& choose(const Eigen::Vector3d& n, const Eigen::Vector3d& mirror) const noexcept;

  int views() const noexcept { return views_; }

  /// The mirror of unit normal n about the line of sight `ray` (camera centre to the wheel).
  static Eigen::Vector3d mirror_about(const Eigen::Vector3d& n, const Eigen::Vector3d& ray) noexcept;

 private:
  std::array<Eigen::Vector3d, 2> h_{Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ()};
  std::array<double, 2> cost_{0.0, 0.0};
  int views_ = 0;
};

}  // namespace fsm
