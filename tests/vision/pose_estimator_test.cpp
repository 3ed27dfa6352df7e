#include "vision/pose_estimator.hpp"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "ordered_draw.hpp"
#include "valve_frames.hpp"
#include "vision/estimate_filter.hpp"

using namespace testing_support;

namespace {

constexpr double kDeg = M_PI / 180.0;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The four LEDs of a valve pose projected, ordered as the detector orders them, plus noise.
std::array<Eigen::Vector2d, 4> observe(const vision::CameraModel& cam, const Eigen::Isometry3d& T,
                                       double led_front, double sigma, std::mt19937_64& rng) {
  ValveFrameSpec s;
  s.T_cam_valve = T;
  s.led_front = led_front;
  std::normal_distribution<double> n(0.0, sigma);
  std::array<Eigen::Vector2d, 4> px;
  const auto p = led_points_cam(s);
  for (int i = 0; i < 4; ++i) {
    cam.project(p[i], px[i]);
    px[i] += valved_test::draw2(n, rng);
  }
  // clockwise on screen from the top-left, as LedDetection promises
  const Eigen::Vector2d c = 0.25 * (px[0] + px[1] + px[2] + px[3]);
  std::sort(px.begin(), px.end(), [&](const auto& a, const auto& b) {
    return std::atan2(a.y() - c.y(), a.x() - c.x()) < std::atan2(b.y() - c.y(), b.x() - c.x());
  });
  int first = 0;
  double best = 1e9;
  for (int i = 0; i < 4; ++i) {
    const double d =
        std::abs(std::remainder(std::atan2(px[i].y() - c.y(), px[i].x() - c.x()) + 0.75 * M_PI, 2 * M_PI));
    if (d < best) {
      best = d;
      first = i;
    }
  }
  std::rotate(px.begin(), px.begin() + first, px.end());
  return px;
}

struct Errors {
  double pos_m, normal_rad;
};

Errors errors(const vision::ValvePose& p, const Eigen::Isometry3d& T) {
  return {(p.position_cam - T.translation()).norm(),
          std::acos(std::clamp(p.normal_cam.dot(T.linear().col(2)), -1.0, 1.0))};
}

vision::PoseEstimator estimator(vision::PoseMethod m, bool virtual_camera = true) {
  vision::PoseEstimatorParams p;
  p.method = m;
  p.led_front_m = 0.006;
  p.square_side_m = 0.05 * std::sqrt(2.0);  // the LEDs of valve_frames.hpp
  p.virtual_camera = virtual_camera;
  return vision::PoseEstimator(vision::CameraModel{}, p);
}

}  // namespace

class PoseAccuracy : public ::testing::TestWithParam<vision::PoseMethod> {};

TEST_P(PoseAccuracy, SingleFramesAtHalfPixelNoiseMeetTheBudget) {
  const std::uint64_t seed = 21;
  std::mt19937_64 rng(seed);
  const vision::CameraModel cam;
  const auto est = estimator(GetParam());
  std::vector<double> pe, ne;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Isometry3d T = random_valve_pose(rng);
    vision::ValvePose p;
    ASSERT_TRUE(est.estimate(observe(cam, T, 0.006, 0.5, rng), p)) << "seed " << seed << " trial " << i;
    const Errors e = errors(p, T);
    pe.push_back(e.pos_m);
    ne.push_back(e.normal_rad);
  }
  std::printf("median position %.2f mm, normal %.2f deg\n", median(pe) * 1e3, median(ne) / kDeg);
  EXPECT_LE(median(pe), 0.005) << "seed " << seed;
  EXPECT_LE(median(ne), 2.0 * kDeg) << "seed " << seed;
}

TEST_P(PoseAccuracy, FilterOverTwentyFramesMeetsTheTighterBudget) {
  const std::uint64_t seed = 22;
  std::mt19937_64 rng(seed);
  const vision::CameraModel cam;
  const auto est = estimator(GetParam());
  std::vector<double> pe, ne;
  for (int trial = 0; trial < 60; ++trial) {
    // The procedure's final estimate: zoomed and centred (sec. 4), 0.3-0.5 m, tilts to 60 deg.
    const Eigen::Isometry3d T = random_valve_pose(rng, 0.15, 0.3, 0.5);
    vision::EstimateFilter filter(1.3, 2.0);
    vision::ValvePose prev;
    for (int k = 0; k < 20; ++k) {
      vision::ValvePose p;
      if (est.estimate(observe(cam, T, 0.006, 0.5, rng), p, prev.valid ? &prev : nullptr)) {
        filter.add(p);
        prev = p;
      }
    }
    const auto r = filter.result();
    ASSERT_TRUE(r.valid);
    pe.push_back((r.position_cam - T.translation()).norm());
    ne.push_back(std::acos(std::clamp(r.normal_cam.dot(T.linear().col(2)), -1.0, 1.0)));
  }
  std::printf("filtered median position %.2f mm, normal %.2f deg\n", median(pe) * 1e3, median(ne) / kDeg);
  EXPECT_LE(median(pe), 0.003) << "seed " << seed;
  EXPECT_LE(median(ne), 1.0 * kDeg) << "seed " << seed;
}

INSTANTIATE_TEST_SUITE_P(Methods, PoseAccuracy,
                         ::testing::Values(vision::PoseMethod::kIppeSquare,
                                           vision::PoseMethod::kCoplanarPosit),
                         [](const auto& info) {
                           return info.param == vision::PoseMethod::kIppeSquare ? std::string("Ippe")
                                                                                : std::string("Posit");
                         });

TEST(PoseEstimator, NoiseFreePointsGiveTheExactPose) {
  std::mt19937_64 rng(23);
  const vision::CameraModel cam;
  for (auto m : {vision::PoseMethod::kIppeSquare, vision::PoseMethod::kCoplanarPosit}) {
    const auto est = estimator(m);
    for (int i = 0; i < 50; ++i) {
      const Eigen::Isometry3d T = random_valve_pose(rng, 0.8);
      vision::ValvePose p;
      ASSERT_TRUE(est.estimate(observe(cam, T, 0.006, 0.0, rng), p, nullptr, nullptr));
      const Errors e = errors(p, T);
      EXPECT_LT(e.pos_m, 1e-5);
      EXPECT_LT(e.normal_rad, 1e-4);
      EXPECT_LT(p.reprojection_px, 1e-3);
      EXPECT_LT(p.normal_cam.dot(p.position_cam), 0.0);  // eta points back toward the camera
    }
  }
}

TEST(PoseEstimator, VirtualCameraKeepsPositAccurateFarOffAxis) {
  std::mt19937_64 rng(24);
  const vision::CameraModel cam;
  const auto with = estimator(vision::PoseMethod::kCoplanarPosit, true);
  const auto without = estimator(vision::PoseMethod::kCoplanarPosit, false);
  std::vector<double> nw, nwo;
  for (int i = 0; i < 200; ++i) {
    const double ax = (i % 2 ? 1 : -1) * 0.85, ay = 0.45;  // about 49 and 24 deg off-axis
    const Eigen::Isometry3d T = valve_pose(0.5, ax, ay, 0.5 * (i % 5) / 4.0, i * 0.7, i * 0.3);
    vision::ValvePose a, b;
    const auto px = observe(cam, T, 0.006, 0.5, rng);
    ASSERT_TRUE(with.estimate(px, a));
    if (without.estimate(px, b)) {
      nwo.push_back(errors(b, T).normal_rad);
    } else {
      nwo.push_back(M_PI);
    }
    nw.push_back(errors(a, T).normal_rad);
  }
  std::printf("off-axis POSIT normal median: virtual camera %.2f deg, plain %.2f deg\n", median(nw) / kDeg,
              median(nwo) / kDeg);
  EXPECT_LE(median(nw), 3.0 * kDeg);
  EXPECT_LE(median(nw), median(nwo));
}

TEST(PoseEstimator, PreviousPoseResolvesTheMirrorAmbiguity) {
  // Tilted 25 deg at 0.8 m with 1 px noise: the mirror solution often fits about as well. With
  // the previous pose (here: the truth) the estimator must pick the wrong one less than half as often.
  const std::uint64_t seed = 25;
  std::mt19937_64 rng(seed);
  const vision::CameraModel cam;
  const auto est = estimator(vision::PoseMethod::kIppeSquare);
  int wrong_with = 0, wrong_without = 0, ambiguous = 0;
  const int trials = 300;
  for (int i = 0; i < trials; ++i) {
    const Eigen::Isometry3d T = valve_pose(0.8, 0.1, 0.0, 25 * kDeg, i * 0.37, 0.0);
    vision::ValvePose truth;
    truth.valid = true;
    truth.normal_cam = T.linear().col(2);
    const auto px = observe(cam, T, 0.006, 1.0, rng);
    vision::ValvePose p, q;
    ASSERT_TRUE(est.estimate(px, p, &truth));
    ASSERT_TRUE(est.estimate(px, q));
    if (p.ambiguous) ++ambiguous;
    if (errors(p, T).normal_rad > 10 * kDeg) ++wrong_with;
    if (errors(q, T).normal_rad > 10 * kDeg) ++wrong_without;
  }
  std::printf("mirror flips: %d/%d without the previous pose, %d/%d with it (%d ambiguous)\n", wrong_without,
              trials, wrong_with, trials, ambiguous);
  EXPECT_GT(ambiguous, 0) << "seed " << seed;
  EXPECT_LT(2 * wrong_with, wrong_without) << "seed " << seed;
}

TEST(PoseEstimator, RejectsNonFinitePoints) {
  const auto est = estimator(vision::PoseMethod::kIppeSquare);
  std::array<Eigen::Vector2d, 4> px{Eigen::Vector2d(1, 1), Eigen::Vector2d(NAN, 1), Eigen::Vector2d(2, 2),
                                    Eigen::Vector2d(1, 2)};
  vision::ValvePose p;
  EXPECT_FALSE(est.estimate(px, p));
  EXPECT_FALSE(p.valid);
}

TEST(PoseEstimator, PositPathDoesNotAllocate) {
  std::mt19937_64 rng(26);
  const vision::CameraModel cam;
  const auto est = estimator(vision::PoseMethod::kCoplanarPosit);
  const auto px = observe(cam, random_valve_pose(rng), 0.006, 0.5, rng);
  vision::ValvePose p;
  testing_support::AllocationScope scope;
  EXPECT_TRUE(est.estimate(px, p));
  EXPECT_EQ(scope.count(), 0u);
}

TEST(ValveAngles, PitchAndYawFollowEquationsOneAndTwo) {
  for (double a : {-0.6, -0.1, 0.0, 0.3, 0.9}) {
    EXPECT_NEAR(vision::pitch_alpha(Eigen::Vector3d(0, -std::sin(a), -std::cos(a))), a, 1e-12);
    EXPECT_NEAR(vision::yaw_beta(Eigen::Vector3d(-std::sin(a), 0, -std::cos(a))), a, 1e-12);
    EXPECT_NEAR(vision::yaw_beta(Eigen::Vector3d(0, -std::sin(a), -std::cos(a))), 0.0, 1e-12);
  }
}

TEST(ValveAngles, RollFollowsEquationThree) {
  EXPECT_NEAR(vision::roll_phi(0.0), M_PI / 4, 1e-12);
  EXPECT_NEAR(vision::roll_phi(M_PI / 4), 0.0, 1e-12);
  EXPECT_NEAR(vision::roll_phi(M_PI / 2), -M_PI / 4, 1e-12);
  EXPECT_NEAR(vision::roll_phi(3 * M_PI / 4), 0.0, 1e-12);
  EXPECT_NEAR(vision::roll_phi(0.9 * M_PI), M_PI - (M_PI / 4 + 0.9 * M_PI), 1e-12);
}

TEST(ValveAngles, GammaIsTheLedNearestTheHorizontalLine) {
  std::mt19937_64 rng(27);
  const vision::CameraModel cam;
  const auto est = estimator(vision::PoseMethod::kIppeSquare);
  for (double roll : {0.0, 0.2, 0.5, 0.7, 1.0, 1.4, -0.3}) {
    const Eigen::Isometry3d T = valve_pose(0.5, 0.0, 0.0, 0.0, 0.0, roll);
    vision::ValvePose p;
    ASSERT_TRUE(est.estimate(observe(cam, T, 0.006, 0.0, rng), p)) << roll;
    double r = std::fmod(roll + 2 * M_PI, M_PI / 2);  // LEDs every 90 deg
    const double expected = r <= M_PI / 4 ? r : r + M_PI / 2;
    EXPECT_NEAR(p.gamma_rad, expected, 1e-6) << roll;
    EXPECT_NEAR(p.phi_rad, vision::roll_phi(expected), 1e-6);
    EXPECT_LE(std::abs(p.phi_rad), M_PI / 4 + 1e-9);
  }
}
