// The planar ambiguity of sec. 3.2 settled over views: the wheel's normal is fixed in the base
// frame, the mirror solution turns with the line of sight.
#include "fsm/normal_vote.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "ordered_draw.hpp"

namespace {

double angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

/// Views of a wheel at `wheel` with normal `truth` from camera centres swinging round it; the
/// estimator picks the mirror when `wrong(k)` says so, with a little noise either way.
template <class Wrong>
fsm::NormalVote watch(const Eigen::Vector3d& wheel, const Eigen::Vector3d& truth, Wrong wrong, int views,
                      std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, 0.01);
  fsm::NormalVote vote;
  for (int k = 0; k < views; ++k) {
    // From 35 degrees off the normal to 5 degrees off it, as steps 2 and 3 move the camera.
    const double off = (35.0 - 30.0 * k / (views - 1)) * M_PI / 180.0;
    const Eigen::Vector3d side = truth.unitOrthogonal();
    const Eigen::Vector3d camera = wheel + 0.3 * (std::cos(off) * truth + std::sin(off) * side);
    const Eigen::Vector3d ray = wheel - camera;
    Eigen::Vector3d n = (truth + valved_test::draw3(noise, rng)).normalized();
    Eigen::Vector3d m = fsm::NormalVote::mirror_about(n, ray);
    if (wrong(k)) std::swap(n, m);
    vote.add(n, m);
  }
  return vote;
}

}  // namespace

TEST(NormalVote, MirrorAboutTheLineOfSightIsTheOtherSolution) {
  const Eigen::Vector3d ray(0.0, 0.0, 1.0);
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, 0.0, -1.0).normalized();
  const Eigen::Vector3d m = fsm::NormalVote::mirror_about(n, ray);
  EXPECT_NEAR(m.x(), -n.x(), 1e-12);
  EXPECT_NEAR(m.z(), n.z(), 1e-12);
  EXPECT_NEAR(angle(n, -ray), angle(m, -ray), 1e-12);  // equally oblique, the other side
}

TEST(NormalVote, TheTrueNormalWinsWhateverTheEstimatorPicked) {
  std::mt19937 rng(3);
  const Eigen::Vector3d wheel(0.8, 0.3, 0.2);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d truth =
        Eigen::Vector3d(-1.0, 0.4 * std::sin(trial), 0.4 * std::cos(trial)).normalized();
    std::bernoulli_distribution coin(0.5);
    const std::array<fsm::NormalVote, 3> votes{
        watch(
            wheel, truth, [](int) { return true; }, 40, rng),  // always the mirror
        watch(
            wheel, truth, [](int k) { return k < 20; }, 40, rng),  // the mirror, then right
        watch(
            wheel, truth, [&](int) { return coin(rng); }, 40, rng)};  // either, at random
    for (const fsm::NormalVote& v : votes) {
      // A nearly frontal last view: its two candidates are 10 degrees apart.
      const Eigen::Vector3d ray = -(std::cos(0.087) * truth + std::sin(0.087) * truth.unitOrthogonal());
      const Eigen::Vector3d m = fsm::NormalVote::mirror_about(truth, ray);
      EXPECT_LT(angle(v.choose(truth, m), truth), 1e-12) << trial;
      EXPECT_LT(angle(v.choose(m, truth), truth), 1e-12) << trial;
    }
  }
}

TEST(NormalVote, WithoutViewsTheEstimatorsOwnChoiceStands) {
  fsm::NormalVote v;
  const Eigen::Vector3d a(-1, 0, 0), b = Eigen::Vector3d(-1, 0.2, 0).normalized();
  EXPECT_EQ(v.choose(a, b), a);
  v.add(a, b);
  EXPECT_EQ(v.choose(a, b), a);  // one view cannot tell: the estimator's pick
  v.reset();
  EXPECT_EQ(v.views(), 0);
}
