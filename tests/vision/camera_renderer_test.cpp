#include "sim/camera_renderer.hpp"

#include <random>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "alloc_counter.hpp"
#include "valve_frames.hpp"

using namespace testing_support;

namespace {

// Brightness-weighted centroid of the saturated core around a pixel.
Eigen::Vector2d core_centroid(const cv::Mat& img, const Eigen::Vector2d& near, int half = 8) {
  double sw = 0, su = 0, sv = 0;
  for (int v = std::max(0, int(near.y()) - half); v <= std::min(img.rows - 1, int(near.y()) + half); ++v) {
    for (int u = std::max(0, int(near.x()) - half); u <= std::min(img.cols - 1, int(near.x()) + half); ++u) {
      const cv::Vec3b p = img.at<cv::Vec3b>(v, u);
      const double w = std::max(0, std::min({p[0], p[1], p[2]}) - 180);
      sw += w;
      su += w * u;
      sv += w * v;
    }
  }
  return sw > 0 ? Eigen::Vector2d(su / sw, sv / sw) : Eigen::Vector2d(-1, -1);
}

}  // namespace

TEST(CameraRenderer, LedCentroidsMatchProjectionWithinHalfPixel) {
  const std::uint64_t seed = 11;
  std::mt19937_64 rng(seed);
  sim::CameraRenderer r{vision::CameraModel{}};
  cv::Mat img;
  for (int trial = 0; trial < 12; ++trial) {
    ValveFrameSpec s;
    s.T_cam_valve = random_valve_pose(rng);
    s.conditions.noise_sigma = 0.0;
    s.conditions.blur_sigma_px = trial % 2 ? 1.0 : 0.0;
    r.render(make_valve_scene(s), Eigen::Isometry3d::Identity(), trial, img);
    for (const auto& p : led_points_cam(s)) {
      Eigen::Vector2d px;
      ASSERT_TRUE(r.project(p, Eigen::Isometry3d::Identity(), px));
      const Eigen::Vector2d c = core_centroid(img, px);
      EXPECT_LT((c - px).norm(), 0.5) << "seed " << seed << " trial " << trial;
    }
  }
}

TEST(CameraRenderer, IsDeterministicPerSeed) {
  sim::CameraRenderer r{vision::CameraModel{}};
  ValveFrameSpec s;
  s.T_cam_valve = valve_pose(0.5, 0.1, 0.0, 0.3, 0.0, 0.0);
  s.conditions.noise_sigma = 3.0;
  const auto scene = make_valve_scene(s);
  cv::Mat a, b, c;
  r.render(scene, Eigen::Isometry3d::Identity(), 5, a);
  r.render(scene, Eigen::Isometry3d::Identity(), 6, c);
  r.render(scene, Eigen::Isometry3d::Identity(), 5, b);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
}

TEST(CameraRenderer, NoiseHasTheConfiguredSigma) {
  sim::CameraRenderer r{vision::CameraModel{}};
  sim::RenderScene scene;
  scene.background_bgr = Eigen::Vector3d(100, 100, 100);
  scene.conditions.noise_sigma = 4.0;
  cv::Mat img;
  r.render(scene, Eigen::Isometry3d::Identity(), 1, img);
  cv::Scalar mean, sd;
  cv::meanStdDev(img.reshape(1), mean, sd);
  EXPECT_NEAR(mean[0], 100.0, 0.5);
  EXPECT_NEAR(sd[0], 4.0, 0.4);
}

TEST(CameraRenderer, NoiseSaturatesAtBlackAndWhiteInsteadOfWrapping) {
  sim::CameraRenderer r{vision::CameraModel{}};
  for (const double level : {2.0, 253.0}) {
    sim::RenderScene scene;
    scene.background_bgr = Eigen::Vector3d(level, level, level);
    scene.conditions.noise_sigma = 4.0;
    scene.conditions.blur_sigma_px = 0.0;
    cv::Mat img;
    r.render(scene, Eigen::Isometry3d::Identity(), 3, img);
    double lo = 0.0, hi = 0.0;
    cv::minMaxLoc(img.reshape(1), &lo, &hi);
    // Noise of 4 levels never moves a pixel 40 levels; a wrap past 0 or 255 moves it ~250.
    EXPECT_GT(lo, level - 40.0) << "background " << level;
    EXPECT_LT(hi, level + 40.0) << "background " << level;
    EXPECT_EQ(level < 128.0 ? lo : hi, level < 128.0 ? 0.0 : 255.0) << "background " << level;
  }
}

TEST(CameraRenderer, ReflectionIsItsRotatedGaussianOnADarkBackground) {
  const vision::CameraModel k;
  sim::CameraRenderer r{k};
  sim::RenderScene scene;
  scene.background_bgr = Eigen::Vector3d(0, 0, 0);
  scene.conditions.noise_sigma = 0.0;
  scene.conditions.blur_sigma_px = 0.0;
  sim::RenderReflection g;
  g.p_world = Eigen::Vector3d(0.05, -0.03, 1.0);
  g.normal_world = -Eigen::Vector3d::UnitZ();
  g.radius_m = 0.03;
  g.elongation = 3.0;
  g.angle_rad = 0.6;
  g.bgr = Eigen::Vector3d(255, 255, 255);
  g.intensity = 0.5;
  scene.reflections.push_back(g);
  cv::Mat img;
  r.render(scene, Eigen::Isometry3d::Identity(), 1, img);
  // The renderer's spot model: short sigma f r / z / 1.5 px, long one elongation times that,
  // peak 1.6 x intensity of full scale.
  Eigen::Vector2d c;
  ASSERT_TRUE(r.project(g.p_world, Eigen::Isometry3d::Identity(), c));
  const double f = 0.5 * (k.fx + k.fy);
  const double ss = f * g.radius_m / g.p_world.z() / 1.5, sl = g.elongation * ss;
  const double peak = 255.0 * 1.6 * g.intensity;
  const double ca = std::cos(g.angle_rad), sa = std::sin(g.angle_rad);
  int checked = 0;
  for (int v = int(c.y()) - 60; v <= int(c.y()) + 60; v += 3) {
    for (int u = int(c.x()) - 90; u <= int(c.x()) + 90; u += 3) {
      const double dx = u - c.x(), dy = v - c.y();
      const double a = dx * ca + dy * sa, b = -dx * sa + dy * ca;
      const double want = std::min(255.0, peak * std::exp(-(a * a / (2 * sl * sl) + b * b / (2 * ss * ss))));
      if (std::abs(dx) > 3.5 * sl || std::abs(dy) > 3.5 * sl) continue;  // outside the drawn window
      ASSERT_NEAR(img.at<cv::Vec3b>(v, u)[1], want, 1.0) << "pixel " << u << ", " << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(CameraRenderer, NearerPanelHidesLedsBehindIt) {
  sim::CameraRenderer r{vision::CameraModel{}};
  ValveFrameSpec s;
  s.T_cam_valve = valve_pose(0.6, 0.0, 0.0, 0.0, 0.0, 0.0);
  s.conditions.noise_sigma = 0.0;
  auto scene = make_valve_scene(s);
  sim::RenderPanel plate;  // a small plate in front of the right half of the wheel
  plate.T_world_panel = Eigen::Isometry3d(Eigen::Translation3d(0.05, 0.0, 0.4));
  plate.width_m = 0.05;
  plate.height_m = 0.2;
  plate.bgr = Eigen::Vector3d(30, 30, 30);
  scene.panels.push_back(plate);
  cv::Mat img;
  r.render(scene, Eigen::Isometry3d::Identity(), 1, img);
  int visible = 0;
  for (const auto& p : led_points_cam(s)) {
    Eigen::Vector2d px;
    r.project(p, Eigen::Isometry3d::Identity(), px);
    const cv::Vec3b v = img.at<cv::Vec3b>(int(px.y()), int(px.x()));
    if (std::min({v[0], v[1], v[2]}) > 200) ++visible;
  }
  EXPECT_EQ(visible, 3);  // the LED at +x (angle 0) is behind the plate
}

TEST(CameraRenderer, DistortedProjectionMatchesOpenCv) {
  vision::CameraModel k;
  k.distortion = {-0.28, 0.09, 0.001, -0.0005, -0.012};
  sim::CameraRenderer r(k);
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  std::vector<cv::Point3d> obj{{0.1, -0.05, 0.5}, {-0.3, 0.2, 0.6}, {0.0, 0.0, 1.0}, {0.4, 0.3, 0.7}};
  std::vector<cv::Point2d> ref;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, k.distortion, ref);
  for (std::size_t i = 0; i < obj.size(); ++i) {
    Eigen::Vector2d px;
    ASSERT_TRUE(r.project_cam(Eigen::Vector3d(obj[i].x, obj[i].y, obj[i].z), px));
    EXPECT_NEAR(px.x(), ref[i].x, 1e-6);
    EXPECT_NEAR(px.y(), ref[i].y, 1e-6);
  }
  Eigen::Vector2d px;
  EXPECT_FALSE(r.project_cam(Eigen::Vector3d(0, 0, -1), px));
}

TEST(CameraRenderer, DistortedFrameKeepsLedsAtTheirDistortedProjection) {
  vision::CameraModel k;
  k.distortion = {-0.2, 0.05, 0.0, 0.0, 0.0};
  sim::CameraRenderer r(k);
  ValveFrameSpec s;
  s.T_cam_valve = valve_pose(0.5, 0.4, 0.2, 0.3, 1.0, 0.2);
  s.conditions.noise_sigma = 0.0;
  cv::Mat img;
  r.render(make_valve_scene(s), Eigen::Isometry3d::Identity(), 1, img);
  for (const auto& p : led_points_cam(s)) {
    Eigen::Vector2d px;
    r.project_cam(p, px);
    EXPECT_LT((core_centroid(img, px) - px).norm(), 0.6);
  }
}

TEST(CameraRenderer, ReusesItsOutputAndDoesNotAllocateWithoutBlur) {
  sim::CameraRenderer r{vision::CameraModel{}};
  ValveFrameSpec s;
  s.T_cam_valve = valve_pose(0.5, 0.0, 0.0, 0.4, 0.0, 0.0);
  s.conditions.noise_sigma = 2.0;
  const auto scene = make_valve_scene(s);
  cv::Mat img;
  r.render(scene, Eigen::Isometry3d::Identity(), 1, img);
  const void* data = img.data;
  testing_support::AllocationScope scope;
  r.render(scene, Eigen::Isometry3d::Identity(), 2, img);
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(img.data, data);
}

TEST(CameraRenderer, RejectsBadIntrinsics) {
  vision::CameraModel k;
  k.fx = 0.0;
  EXPECT_THROW(sim::CameraRenderer{k}, std::invalid_argument);
}
