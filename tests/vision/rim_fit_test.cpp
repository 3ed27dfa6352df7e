#include "vision/rim_fit.hpp"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "valve_frames.hpp"
#include "vision/estimate_filter.hpp"
#include "vision/led_detector.hpp"
#include "vision/pose_estimator.hpp"

using namespace testing_support;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

double angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
}

struct Pipeline {
  vision::CameraModel cam;
  vision::LedDetector det{cam, [] {
                            vision::LedDetectorParams p;
                            p.square_tolerance = 0.4;
                            p.tracking = false;
                            return p;
                          }()};
  vision::PoseEstimator est{cam, [] {
                              vision::PoseEstimatorParams p;
                              p.led_front_m = 0.006;
                              return p;
                            }()};
  vision::RimFitter rim{cam, vision::RimFitParams{}};
};

// The hand camera's views in the procedure: looking (0.4-0.6 m) and zoomed (0.25 m), tilted.
ValveFrameSpec placement_error_frame(std::mt19937_64& rng, double range_min, double range_max) {
  ValveFrameSpec s;
  s.T_cam_valve = random_valve_pose(rng, 0.35, range_min, range_max, 50.0 * M_PI / 180.0);
  s.led_bgr = kGreen;
  s.wheel_bgr = Eigen::Vector3d(40, 50, 160);
  s.conditions.noise_sigma = 2.0;
  s.conditions.blur_sigma_px = 0.5;
  add_placement_errors(s, rng, 0.0015);
  return s;
}

}  // namespace

// LED placement errors (1.5 mm per axis, as the paper scene) tilt the 4-point pose by degrees;
// the rim, a circle of known radius, does not care where the LEDs were glued.
TEST(RimFitter, RemovesTheTiltThatLedPlacementErrorsCause) {
  const std::uint64_t seed = 1234;
  std::mt19937_64 rng(seed);
  sim::CameraRenderer r{vision::CameraModel{}};
  Pipeline p;
  std::vector<double> led_n, rim_n, led_p, rim_p, roll;
  int frames = 0, fitted = 0;
  cv::Mat img;
  for (int i = 0; i < 40; ++i) {
    const ValveFrameSpec s = placement_error_frame(rng, 0.22, 0.6);
    r.render(make_valve_scene(s), Eigen::Isometry3d::Identity(), seed + i, img);
    const vision::LedDetection d = p.det.detect(img);
    if (!d.found) continue;
    vision::ValvePose leds, fused;
    if (!p.est.estimate(d.points, leds)) continue;
    ++frames;
    const Eigen::Vector3d n_true = s.T_cam_valve.linear().col(2), c_true = s.T_cam_valve.translation();
    led_n.push_back(angle(leds.normal_cam, n_true));
    led_p.push_back((leds.position_cam - c_true).norm());
    if (!p.rim.refine(img, leds, d.points, fused)) continue;
    ++fitted;
    EXPECT_TRUE(fused.from_rim);
    rim_n.push_back(angle(fused.normal_cam, n_true));
    rim_p.push_back((fused.position_cam - c_true).norm());
    // Roll still from the LEDs: the fused first LED direction within a few degrees of one of
    // the nominal LED directions (the LEDs' quarter-turn symmetry).
    const Eigen::Vector3d led_dir = (fused.R_cam_valve * Eigen::Vector3d(-1.0, 1.0, 0.0)).normalized();
    double roll_err = M_PI;
    for (int k = 0; k < 4; ++k) {
      const double a = s.led_angle0 + k * M_PI / 2;
      roll_err = std::min(
          roll_err, angle(led_dir, s.T_cam_valve.linear() * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0)));
    }
    roll.push_back(roll_err);
    EXPECT_LT(fused.normal_cam.dot(fused.position_cam), 0.0);
  }
  std::printf(
      "placement errors: LEDs median normal %.2f deg, position %.2f mm; rim %.2f deg, %.2f mm (%d/%d)\n",
      median(led_n) * 180 / M_PI, median(led_p) * 1e3, median(rim_n) * 180 / M_PI, median(rim_p) * 1e3,
      fitted, frames);
  ASSERT_GE(frames, 30) << "seed " << seed;
  EXPECT_GE(fitted, frames * 9 / 10) << "seed " << seed;
  EXPECT_LT(median(rim_n), 1.0 * M_PI / 180) << "seed " << seed;
  EXPECT_LT(median(rim_p), 0.003) << "seed " << seed;
  EXPECT_LT(median(rim_n), 0.5 * median(led_n)) << "seed " << seed;
  EXPECT_LT(median(roll), 2.0 * M_PI / 180) << "seed " << seed;
  EXPECT_LT(median(roll), 2.0 * M_PI / 180) << "seed " << seed;
}

// The filter of sec. 4 over 20 frames of one valve (fixed placement errors, new noise each
// frame): the LEDs' bias survives averaging, the rim's estimate does not have it.
TEST(RimFitter, FilteredEstimateOfOneValveMeetsTheProcedureBudget) {
  const std::uint64_t seed = 77;
  std::mt19937_64 rng(seed);
  sim::CameraRenderer r{vision::CameraModel{}};
  Pipeline p;
  std::vector<double> ne, pe;
  cv::Mat img;
  for (int v = 0; v < 8; ++v) {
    const ValveFrameSpec s = placement_error_frame(rng, 0.25, 0.3);
    vision::EstimateFilter filter;
    for (int f = 0; f < 20; ++f) {
      r.render(make_valve_scene(s), Eigen::Isometry3d::Identity(), seed * 100 + v * 20 + f, img);
      const vision::LedDetection d = p.det.detect(img);
      vision::ValvePose leds, fused;
      if (!d.found || !p.est.estimate(d.points, leds)) continue;
      if (p.rim.refine(img, leds, d.points, fused)) filter.add(fused);
    }
    const vision::FilteredEstimate e = filter.result();
    ASSERT_TRUE(e.valid) << "seed " << seed << " valve " << v;
    ne.push_back(angle(e.normal_cam, s.T_cam_valve.linear().col(2)));
    pe.push_back((e.position_cam - s.T_cam_valve.translation()).norm());
  }
  std::printf("filtered over 20 frames: median normal %.2f deg, position %.2f mm\n", median(ne) * 180 / M_PI,
              median(pe) * 1e3);
  EXPECT_LT(median(ne), 1.0 * M_PI / 180) << "seed " << seed;
  EXPECT_LT(median(pe), 0.003) << "seed " << seed;
}

TEST(RimFitter, WithoutAVisibleRimTheLedPoseStands) {
  sim::CameraRenderer r{vision::CameraModel{}};
  Pipeline p;
  ValveFrameSpec s;
  s.T_cam_valve = valve_pose(0.3, 0.0, 0.0, 0.5, 0.3, 0.2);
  cv::Mat img, grey;
  r.render(make_valve_scene(s), Eigen::Isometry3d::Identity(), 5, img);
  const vision::LedDetection d = p.det.detect(img);
  ASSERT_TRUE(d.found) << vision::to_string(d.reason);
  vision::ValvePose leds, out;
  ASSERT_TRUE(p.est.estimate(d.points, leds));
  ASSERT_TRUE(p.rim.refine(img, leds, d.points, out));
  // The same view with the wheel painted grey like its panel: no rim to find by its colour.
  s.wheel_bgr = Eigen::Vector3d(140, 145, 150);
  r.render(make_valve_scene(s), Eigen::Isometry3d::Identity(), 5, grey);
  EXPECT_FALSE(p.rim.refine(grey, leds, d.points, out));
  EXPECT_FALSE(out.from_rim);
  EXPECT_TRUE(out.valid);
  EXPECT_EQ(out.normal_cam, leds.normal_cam);
  EXPECT_EQ(out.position_cam, leds.position_cam);
  EXPECT_FALSE(p.rim.last().ok);
}

TEST(RimFitter, WrongSizedFrameOrInvalidPoseIsRefused) {
  Pipeline p;
  vision::ValvePose leds;
  leds.valid = true;
  leds.position_cam = Eigen::Vector3d(0, 0, 0.3);
  vision::ValvePose out;
  const std::array<Eigen::Vector2d, 4> px{Eigen::Vector2d(600, 350), Eigen::Vector2d(700, 350),
                                          Eigen::Vector2d(700, 450), Eigen::Vector2d(600, 450)};
  EXPECT_FALSE(p.rim.refine(cv::Mat(10, 10, CV_8UC3, cv::Scalar(0, 0, 0)), leds, px, out));
  EXPECT_FALSE(p.rim.refine(cv::Mat(800, 1280, CV_8UC1, cv::Scalar(0)), leds, px, out));
  leds.valid = false;
  EXPECT_FALSE(p.rim.refine(cv::Mat(800, 1280, CV_8UC3, cv::Scalar(0, 0, 0)), leds, px, out));
}

TEST(RimFitter, RejectsGreyPaintAndBadGeometry) {
  vision::RimFitParams grey;
  grey.rim_bgr = {120.0, 121.0, 119.0};
  EXPECT_THROW(vision::RimFitter(vision::CameraModel{}, grey), std::invalid_argument);
  vision::RimFitParams bad;
  bad.rim_radius_m = 0.0;
  EXPECT_THROW(vision::RimFitter(vision::CameraModel{}, bad), std::invalid_argument);
  vision::RimFitParams rays;
  rays.rays = 1000;
  EXPECT_THROW(vision::RimFitter(vision::CameraModel{}, rays), std::invalid_argument);
}

TEST(RimFitter, DoesNotAllocate) {
  sim::CameraRenderer r{vision::CameraModel{}};
  Pipeline p;
  ValveFrameSpec s;
  s.T_cam_valve = valve_pose(0.3, 0.0, 0.0, 0.5, 0.3, 0.2);
  cv::Mat img;
  r.render(make_valve_scene(s), Eigen::Isometry3d::Identity(), 9, img);
  const vision::LedDetection d = p.det.detect(img);
  ASSERT_TRUE(d.found);
  vision::ValvePose leds, out;
  ASSERT_TRUE(p.est.estimate(d.points, leds));
  bool ok = false;
  {
    testing_support::AllocationScope scope;
    ok = p.rim.refine(img, leds, d.points, out);
    EXPECT_EQ(scope.count(), 0u);
  }
  EXPECT_TRUE(ok);
}
