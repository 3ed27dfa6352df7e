#include "vision/estimate_filter.hpp"

#include <random>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "ordered_draw.hpp"

namespace {

vision::ValvePose sample(double x, double alpha, double beta, double phi = 0.1) {
  vision::ValvePose p;
  p.valid = true;
  p.position_cam = Eigen::Vector3d(x, 0.01, 0.4);
  p.alpha_rad = alpha;
  p.beta_rad = beta;
  p.phi_rad = phi;
  p.normal_cam = Eigen::Vector3d(-std::sin(beta), -std::sin(alpha), -1).normalized();
  return p;
}

}  // namespace

TEST(EstimateFilter, GatesLargePitchAndYaw) {
  vision::EstimateFilter f(1.3, 2.0);
  for (int i = 0; i < 5; ++i) f.add(sample(0.1, 0.1, 0.0));
  f.add(sample(0.5, 1.35, 0.0));
  f.add(sample(0.5, 0.0, -1.4));
  const auto r = f.result();
  ASSERT_TRUE(r.valid);
  EXPECT_EQ(r.gated, 2);
  EXPECT_EQ(r.used, 5);
  EXPECT_NEAR(r.position_cam.x(), 0.1, 1e-12);
}

TEST(EstimateFilter, DropsEstimatesBeyondTwoSigmaThenAveragesAgain) {
  std::mt19937_64 rng(31);
  std::normal_distribution<double> n(0.0, 0.002);
  vision::EstimateFilter f(1.3, 2.0);
  for (int i = 0; i < 19; ++i) {
    const Eigen::Vector2d e = valved_test::draw2(n, rng);
    f.add(sample(0.1 + e.x(), 0.05 + 0.1 * e.y(), 0.0));
  }
  f.add(sample(0.2, 0.05, 0.0));  // a mirror-flip-like outlier in x
  const auto r = f.result();
  ASSERT_TRUE(r.valid);
  EXPECT_GE(r.outliers, 1);
  EXPECT_NEAR(r.position_cam.x(), 0.1, 0.002);
}

TEST(EstimateFilter, AveragesPhiOnItsPeriod) {
  vision::EstimateFilter f(1.3, 3.0);
  f.add(sample(0.1, 0, 0, M_PI / 4 - 0.02));
  f.add(sample(0.1, 0, 0, -M_PI / 4 + 0.02));  // the same wheel orientation, across the fold
  const auto r = f.result();
  EXPECT_NEAR(std::abs(r.phi_rad), M_PI / 4, 1e-9);
}

TEST(EstimateFilter, EmptyOrAllGatedIsInvalidAndInvalidPosesAreRefused) {
  vision::EstimateFilter f;
  EXPECT_FALSE(f.result().valid);
  vision::ValvePose bad;
  EXPECT_FALSE(f.add(bad));
  f.add(sample(0.1, 1.5, 0.0));
  EXPECT_FALSE(f.result().valid);
  EXPECT_EQ(f.result().gated, 1);
}

TEST(EstimateFilter, HasFixedCapacityAndDoesNotAllocate) {
  vision::EstimateFilter f;
  testing_support::AllocationScope scope;
  int added = 0;
  for (int i = 0; i < vision::EstimateFilter::kCapacity + 10; ++i)
    added += f.add(sample(0.1, 0.0, 0.0)) ? 1 : 0;
  const auto r = f.result();
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(added, vision::EstimateFilter::kCapacity);
  EXPECT_TRUE(f.full());
  EXPECT_EQ(r.used, vision::EstimateFilter::kCapacity);
  f.clear();
  EXPECT_EQ(f.size(), 0);
}
