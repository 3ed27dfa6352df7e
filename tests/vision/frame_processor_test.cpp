#include "vision/frame_processor.hpp"

#include <random>

#include <gtest/gtest.h>

#include "valve_frames.hpp"
#include "vision/valve_search.hpp"

using namespace testing_support;

namespace {

vision::FrameProcessor make_processor() {
  vision::FrameProcessorParams p;
  p.pose.led_front_m = 0.006;
  return vision::FrameProcessor(vision::CameraModel{}, p);
}

}  // namespace

TEST(FrameProcessor, RenderedFramesGiveTheTruePose) {
  const std::uint64_t seed = 41;
  std::mt19937_64 rng(seed);
  sim::CameraRenderer r{vision::CameraModel{}};
  auto proc = make_processor();
  std::vector<double> pe, ne;
  cv::Mat img;
  for (int i = 0; i < 30; ++i) {
    ValveFrameSpec s;
    s.T_cam_valve = random_valve_pose(rng, 0.3, 0.3, 0.6);
    s.conditions.noise_sigma = 2.0;
    s.conditions.blur_sigma_px = 0.6;
    r.render(make_valve_scene(s), Eigen::Isometry3d::Identity(), seed + i, img);
    proc.reset();
    const vision::Measurement m = proc.process(img);
    ASSERT_TRUE(m.found) << "seed " << seed << " frame " << i;
    ASSERT_TRUE(m.pose_valid);
    const Eigen::Vector3d pos(m.position_m[0], m.position_m[1], m.position_m[2]);
    const Eigen::Vector3d n(m.normal[0], m.normal[1], m.normal[2]);
    pe.push_back((pos - s.T_cam_valve.translation()).norm());
    ne.push_back(std::acos(std::clamp(n.dot(s.T_cam_valve.linear().col(2)), -1.0, 1.0)));
    EXPECT_NEAR(m.distance_m, pos.norm(), 1e-12);
    EXPECT_NEAR(m.alpha_rad, vision::pitch_alpha(n), 1e-12);
  }
  std::sort(pe.begin(), pe.end());
  std::sort(ne.begin(), ne.end());
  std::printf("rendered frames: median position %.2f mm, normal %.2f deg\n", pe[pe.size() / 2] * 1e3,
              ne[ne.size() / 2] * 180 / M_PI);
  EXPECT_LT(pe[pe.size() / 2], 0.005) << "seed " << seed;
  EXPECT_LT(ne[ne.size() / 2], 2.5 * M_PI / 180) << "seed " << seed;
}

TEST(FrameProcessor, ReportsWhetherTheValveIsInTheRoiBand) {
  sim::CameraRenderer r{vision::CameraModel{}};
  auto proc = make_processor();
  cv::Mat img;
  // (669.6 - ...) / 402.3: centre column at 0.5 of the width needs x ~ 0 at cx = 669.6 (0.523).
  ValveFrameSpec centred;
  centred.T_cam_valve = valve_pose(1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
  r.render(make_valve_scene(centred), Eigen::Isometry3d::Identity(), 1, img);
  auto m = proc.process(img);
  ASSERT_TRUE(m.found);
  EXPECT_TRUE(m.in_roi);
  ValveFrameSpec aside;
  aside.T_cam_valve = valve_pose(1.0, 0.6, 0.0, 0.0, 0.0, 0.0);
  r.render(make_valve_scene(aside), Eigen::Isometry3d::Identity(), 2, img);
  proc.reset();
  m = proc.process(img);
  ASSERT_TRUE(m.found);
  EXPECT_FALSE(m.in_roi);
  EXPECT_GT(m.centre_px[0], 0.6 * 1280);
}

TEST(FrameProcessor, AWrongSizedFrameIsNotAMiss) {
  sim::CameraRenderer r{vision::CameraModel{}};
  auto proc = make_processor();
  ValveFrameSpec s;
  s.T_cam_valve = valve_pose(0.5, 0.05, 0.0, 0.3, 0.5, 0.2);
  cv::Mat img;
  r.render(make_valve_scene(s), Eigen::Isometry3d::Identity(), 3, img);
  ASSERT_TRUE(proc.process(img).pose_valid);
  EXPECT_EQ(proc.process(cv::Mat(10, 10, CV_8UC3)).reason, vision::DetectReason::kBadImage);
  const vision::Measurement again = proc.process(img);
  EXPECT_TRUE(again.tracked) << "a frame of the wrong size is not a frame without the valve";
  const cv::Mat black(800, 1280, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_FALSE(proc.process(black).found);
  EXPECT_FALSE(proc.process(img).tracked);
}

TEST(FrameProcessor, NotFoundLeavesThePoseInvalid) {
  auto proc = make_processor();
  cv::Mat black(800, 1280, CV_8UC3, cv::Scalar(0, 0, 0));
  const auto m = proc.process(black);
  EXPECT_FALSE(m.found);
  EXPECT_FALSE(m.pose_valid);
  EXPECT_EQ(m.reason, vision::DetectReason::kFewerThanFour);
  const auto bad = proc.process(cv::Mat(10, 10, CV_8UC3));
  EXPECT_EQ(bad.reason, vision::DetectReason::kBadImage);
}

TEST(ValveSearch, TheCentreMustBeInTheBandOfFractionsOfTheWidth) {
  vision::LedDetection d;
  d.found = true;
  d.reason = vision::DetectReason::kFound;
  d.points = {Eigen::Vector2d(600, 300), Eigen::Vector2d(660, 300), Eigen::Vector2d(660, 360),
              Eigen::Vector2d(600, 360)};
  auto s = vision::search_lit_valve(d, 1280, {0.4, 0.6});
  EXPECT_TRUE(s.one_valve);
  EXPECT_TRUE(s.in_roi);
  EXPECT_NEAR(s.centre_fraction, 630.0 / 1280, 1e-12);
  s = vision::search_lit_valve(d, 1280, {0.48, 0.6});  // the band's edge (614.4) cuts the square
  EXPECT_TRUE(s.in_roi);
  s = vision::search_lit_valve(d, 1280, {0.5, 0.6});  // the centre (630) outside
  EXPECT_FALSE(s.in_roi);
  d.found = false;
  d.reason = vision::DetectReason::kAmbiguous;
  s = vision::search_lit_valve(d, 1280, {0.4, 0.6});
  EXPECT_FALSE(s.one_valve);
  EXPECT_EQ(s.reason, vision::DetectReason::kAmbiguous);
}
