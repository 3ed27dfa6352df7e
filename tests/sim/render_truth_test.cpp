// The rendered frames agree with the ground truth the world reports.
#include <cmath>

#include <gtest/gtest.h>

#include "sim/world.hpp"
#include "sim_fixture.hpp"

namespace {

// Brightness-weighted centroid of the white core near `guess`: weight = min channel - 200.
bool core_centroid(const cv::Mat& img, const Eigen::Vector2d& guess, int r, Eigen::Vector2d& out) {
  double sw = 0.0, su = 0.0, sv = 0.0;
  const int u0 = static_cast<int>(std::round(guess.x())), v0 = static_cast<int>(std::round(guess.y()));
  for (int v = v0 - r; v <= v0 + r; ++v) {
    for (int u = u0 - r; u <= u0 + r; ++u) {
      if (u < 0 || v < 0 || u >= img.cols || v >= img.rows) return false;
      const cv::Vec3b p = img.at<cv::Vec3b>(v, u);
      const double w = std::max(0, std::min({p[0], p[1], p[2]}) - 200);
      sw += w;
      su += w * u;
      sv += w * v;
    }
  }
  if (sw <= 0.0) return false;
  out = {su / sw, sv / sw};
  return true;
}

sim::Scene clean_scene() {
  sim::Scene s = sim_test::paper();
  s.schedule.clear();
  s.lights.clear();
  s.reflections.clear();
  s.conditions.noise_sigma = 0.0;
  s.conditions.blur_sigma_px = 0.0;
  s.conditions.haze = 0.0;
  return s;
}

TEST(RenderTruth, LedCentroidsMatchTheirProjectionWithinHalfAPixel) {
  const sim::Scene scene = clean_scene();
  sim::World w(sim_test::robot(), scene, 9);
  for (double pan : {0.61, -0.61}) {
    w.set_head_position(pan);
    for (int v = 0; v < w.valve_count(); ++v) w.set_valve_lit(v, true);
    cv::Mat img;
    w.render(sim::CameraId::kHead, img);
    ASSERT_EQ(img.cols, 1280);
    ASSERT_EQ(img.rows, 800);
    const vision::CameraModel k;
    int found = 0;
    double worst = 0.0;
    const int first = pan > 0 ? 0 : 4;
    for (int v = first; v < first + 4; ++v) {
      const sim::ValveTruth t = w.valve_truth(v, sim::CameraId::kHead);
      for (const Eigen::Vector3d& p : t.leds_cam) {
        ASSERT_GT(p.z(), 0.0);
        const Eigen::Vector2d px(k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy);
        Eigen::Vector2d c;
        if (!core_centroid(img, px, 4, c)) continue;
        ++found;
        worst = std::max(worst, (c - px).norm());
        EXPECT_LT((c - px).norm(), 0.5) << "valve " << v << " at " << px.transpose() << " pan " << pan;
      }
    }
    std::printf("pan %.2f: %d of 16 LEDs found, worst centroid error %.3f px\n", pan, found, worst);
    EXPECT_GE(found, 14);  // all but an LED hidden behind its own wheel's rim at most
  }
}

TEST(RenderTruth, DarkValvesShowNoCores) {
  const sim::Scene scene = clean_scene();
  sim::World w(sim_test::robot(), scene, 9);
  w.set_head_position(0.61);
  cv::Mat img;
  w.render(sim::CameraId::kHead, img);
  const vision::CameraModel k;
  for (int v = 0; v < 4; ++v) {
    for (const Eigen::Vector3d& p : w.valve_truth(v, sim::CameraId::kHead).leds_cam) {
      const Eigen::Vector2d px(k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy);
      Eigen::Vector2d c;
      EXPECT_FALSE(core_centroid(img, px, 4, c)) << "valve " << v;
    }
  }
}

TEST(RenderTruth, FramesAreReproducibleAndTheHandCameraFollowsTheArm) {
  auto frame = [](std::uint64_t seed) {
    sim::World w(sim_test::robot(), sim_test::paper(), seed);
    cv::Mat img;
    w.render(sim::CameraId::kLeftHand, img);
    return img;
  };
  const cv::Mat a = frame(3), b = frame(3), c = frame(4);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);  // other noise field and model errors

  sim::World w(sim_test::robot(), sim_test::paper(), 3);
  const Eigen::Isometry3d before = w.true_camera(sim::CameraId::kLeftHand);
  sim::JointVector cmd = sim::JointVector::Zero();
  cmd[0] = 0.5;
  for (int i = 0; i < 20; ++i) {
    w.set_arm_velocity(kinematics::Side::kLeft, cmd);
    w.step(0.02);
  }
  const Eigen::Isometry3d after = w.true_camera(sim::CameraId::kLeftHand);
  EXPECT_GT((after.translation() - before.translation()).norm(), 0.05);
  EXPECT_LT((w.true_camera(sim::CameraId::kRightHand).translation() -
             w.true_pose(kinematics::Side::kRight, kinematics::ToolFrame::kCamera).translation())
                .norm(),
            1e-12);
}

}  // namespace
