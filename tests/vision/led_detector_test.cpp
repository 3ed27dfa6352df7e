#include "vision/led_detector.hpp"

#include <random>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "ordered_draw.hpp"
#include "valve_frames.hpp"

using namespace testing_support;

namespace {

using testing_support::match_error;

enum class Condition {
  kClean,
  kNoiseAndBlur,
  kGreen,
  kBrighterDistractors,
  kReflections,
  kRedLamps,
  kOtherValveUnlit,
  kHaze,
  kDim,
};

const char* name(Condition c) {
  switch (c) {
    case Condition::kClean:
      return "clean";
    case Condition::kNoiseAndBlur:
      return "noise_and_blur";
    case Condition::kGreen:
      return "green";
    case Condition::kBrighterDistractors:
      return "brighter_distractors";
    case Condition::kReflections:
      return "reflections";
    case Condition::kRedLamps:
      return "red_lamps";
    case Condition::kOtherValveUnlit:
      return "other_valve_unlit";
    case Condition::kHaze:
      return "haze";
    case Condition::kDim:
      return "dim_leds";
  }
  return "?";
}

// A point in view near the valve, in front of its panel.
Eigen::Vector3d near_valve(std::mt19937_64& rng, const Eigen::Isometry3d& T) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector2d d = valved_test::draw2(u, rng);
  Eigen::Vector3d off(d.x(), d.y(), 0.0);
  off = off.normalized() * (0.09 + 0.12 * std::abs(u(rng)));
  return T * off + T.linear().col(2) * 0.02;
}

struct Frame {
  sim::RenderScene scene;
  ValveFrameSpec spec;
};

Frame make_frame(Condition c, std::mt19937_64& rng) {
  Frame f;
  f.spec.T_cam_valve = random_valve_pose(rng);
  f.spec.conditions.noise_sigma = 2.0;
  f.spec.conditions.blur_sigma_px = 0.5;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (c == Condition::kGreen) f.spec.led_bgr = kGreen;
  if (c == Condition::kNoiseAndBlur) {
    f.spec.conditions.noise_sigma = 6.0;
    f.spec.conditions.blur_sigma_px = 1.3;
  }
  if (c == Condition::kHaze) {
    f.spec.conditions.haze = 0.5;
    f.spec.conditions.haze_bgr = Eigen::Vector3d(190, 195, 200);
  }
  if (c == Condition::kDim) f.spec.led_intensity = 0.75;
  f.scene = make_valve_scene(f.spec);
  if (c == Condition::kBrighterDistractors) {
    for (int i = 0; i < 4; ++i) {
      sim::RenderLight l;
      l.p_world = near_valve(rng, f.spec.T_cam_valve);
      l.radius_m = 0.006 + 0.015 * u(rng);
      l.intensity = 1.5 + 2.0 * u(rng);
      l.bgr = i % 2 ? Eigen::Vector3d(255, 250, 245) : Eigen::Vector3d(120, 230, 255);  // white, amber
      f.scene.lights.push_back(l);
    }
  }
  if (c == Condition::kReflections) {
    for (int i = 0; i < 3; ++i) {
      sim::RenderReflection r;
      r.p_world = near_valve(rng, f.spec.T_cam_valve);
      r.normal_world = f.spec.T_cam_valve.linear().col(2);
      r.radius_m = 0.004 + 0.01 * u(rng);
      r.elongation = i == 0 ? 1.0 : 2.0 + 4.0 * u(rng);
      r.angle_rad = M_PI * u(rng);
      r.intensity = 1.0 + u(rng);
      f.scene.reflections.push_back(r);
    }
  }
  if (c == Condition::kRedLamps) {  // red indicator lamps (pass the colour test), brighter
    for (int i = 0; i < 2; ++i) {
      sim::RenderLight l;
      l.p_world = near_valve(rng, f.spec.T_cam_valve);
      l.radius_m = 0.005;
      l.intensity = 2.0;
      l.bgr = kRed;
      f.scene.lights.push_back(l);
    }
  }
  if (c == Condition::kOtherValveUnlit) {
    ValveFrameSpec other = f.spec;
    other.lit = false;
    other.panel = false;
    other.T_cam_valve = f.spec.T_cam_valve * Eigen::Translation3d(0.15, 0.0, 0.0);
    add_valve(f.scene, other);
  }
  return f;
}

std::array<Eigen::Vector2d, 4> truth_px(const sim::CameraRenderer& r, const ValveFrameSpec& s) {
  std::array<Eigen::Vector2d, 4> px;
  const auto p = led_points_cam(s);
  for (int i = 0; i < 4; ++i) r.project_cam(p[i], px[i]);
  return px;
}

vision::LedDetector make_detector(vision::DetectorMode mode, bool tracking = false) {
  vision::LedDetectorParams p;
  p.mode = mode;
  p.tracking = tracking;
  return vision::LedDetector(vision::CameraModel{}, p);
}

}  // namespace

class LedDetectorConditions : public ::testing::TestWithParam<Condition> {};

TEST_P(LedDetectorConditions, FastFindsAtLeastAsOftenAsPaperAndIsNeverWrong) {
  const Condition c = GetParam();
  const std::uint64_t seed = 1000 + static_cast<std::uint64_t>(c);
  std::mt19937_64 rng(seed);
  sim::CameraRenderer renderer{vision::CameraModel{}};
  auto fast = make_detector(vision::DetectorMode::kFast);
  auto paper = make_detector(vision::DetectorMode::kPaper);
  const int frames = 14;
  int fast_found = 0, paper_found = 0;
  cv::Mat img;
  for (int i = 0; i < frames; ++i) {
    const Frame f = make_frame(c, rng);
    renderer.render(f.scene, Eigen::Isometry3d::Identity(), seed * 100 + i, img);
    const auto truth = truth_px(renderer, f.spec);
    const auto df = fast.detect(img);
    const auto dp = paper.detect(img);
    if (df.found) {
      ++fast_found;
      EXPECT_LT(match_error(df.points, truth), 1.5)
          << name(c) << " seed " << seed << " frame " << i << " recovered " << df.recovered;
      // Ordered as the model square: clockwise on screen from the top-left.
      const Eigen::Vector2d a = df.points[1] - df.points[0], b = df.points[2] - df.points[1];
      EXPECT_GT(a.x() * b.y() - a.y() * b.x(), 0.0);
    }
    if (dp.found) ++paper_found;
    if (df.found && dp.found) {
      EXPECT_LT(match_error(dp.points, df.points), 2.0) << name(c) << " seed " << seed << " frame " << i;
    }
  }
  RecordProperty("fast_found", fast_found);
  RecordProperty("paper_found", paper_found);
  std::printf("%-22s fast %2d/%d  paper %2d/%d\n", name(c), fast_found, frames, paper_found, frames);
  EXPECT_GE(fast_found, paper_found) << name(c) << " seed " << seed;
  EXPECT_GE(fast_found, frames - 1) << name(c) << " seed " << seed;
}

INSTANTIATE_TEST_SUITE_P(AllConditions, LedDetectorConditions,
                         ::testing::Values(Condition::kClean, Condition::kNoiseAndBlur, Condition::kGreen,
                                           Condition::kBrighterDistractors, Condition::kReflections,
                                           Condition::kRedLamps, Condition::kOtherValveUnlit,
                                           Condition::kHaze, Condition::kDim),
                         [](const auto& info) { return std::string(name(info.param)); });

TEST(LedDetector, UnlitLedsAreNotFound) {
  sim::CameraRenderer r{vision::CameraModel{}};
  ValveFrameSpec s;
  s.T_cam_valve = valve_pose(0.5, 0.1, 0.0, 0.3, 0.0, 0.0);
  s.lit = false;
  cv::Mat img;
  r.render(make_valve_scene(s), Eigen::Isometry3d::Identity(), 3, img);
  for (auto mode : {vision::DetectorMode::kFast, vision::DetectorMode::kPaper}) {
    auto d = make_detector(mode);
    EXPECT_FALSE(d.detect(img).found);
  }
}

TEST(LedDetector, TwoLitValvesAreAmbiguous) {
  sim::CameraRenderer r{vision::CameraModel{}};
  ValveFrameSpec a, b;
  a.T_cam_valve = valve_pose(0.6, -0.15, 0.0, 0.2, 0.0, 0.0);
  b.T_cam_valve = valve_pose(0.6, 0.15, 0.0, 0.2, 0.0, 0.3);
  auto scene = make_valve_scene(a);
  add_valve(scene, b);
  cv::Mat img;
  r.render(scene, Eigen::Isometry3d::Identity(), 3, img);
  auto d = make_detector(vision::DetectorMode::kFast);
  const auto res = d.detect(img);
  EXPECT_FALSE(res.found);
  EXPECT_EQ(res.reason, vision::DetectReason::kAmbiguous);
}

TEST(LedDetector, OccludedLedGivesNotFound) {
  sim::CameraRenderer r{vision::CameraModel{}};
  ValveFrameSpec s;
  s.T_cam_valve = valve_pose(0.6, 0.0, 0.0, 0.0, 0.0, 0.0);
  auto scene = make_valve_scene(s);
  sim::RenderPanel plate;  // hides the LED at +x
  plate.T_world_panel = Eigen::Isometry3d(Eigen::Translation3d(0.05, 0.0, 0.4));
  plate.width_m = 0.05;
  plate.height_m = 0.2;
  plate.bgr = Eigen::Vector3d(60, 60, 60);
  scene.panels.push_back(plate);
  cv::Mat img;
  r.render(scene, Eigen::Isometry3d::Identity(), 3, img);
  for (auto mode : {vision::DetectorMode::kFast, vision::DetectorMode::kPaper}) {
    auto d = make_detector(mode);
    const auto res = d.detect(img);
    EXPECT_FALSE(res.found);
    EXPECT_EQ(res.reason, vision::DetectReason::kFewerThanFour);
  }
}

TEST(LedDetector, BlackAndWhiteFramesGiveNotFound) {
  for (int level : {0, 255, 128}) {
    cv::Mat img(800, 1280, CV_8UC3, cv::Scalar(level, level, level));
    for (auto mode : {vision::DetectorMode::kFast, vision::DetectorMode::kPaper}) {
      auto d = make_detector(mode);
      const auto res = d.detect(img);
      EXPECT_FALSE(res.found) << level;
      EXPECT_NE(res.reason, vision::DetectReason::kFound);
    }
  }
}

TEST(LedDetector, RedLampsInANonSquareLayoutAreNotASquare) {
  // Four red lamps like LEDs, but on a 2:1 rectangle, a kite (and a rhombus): the square check
  // refuses them; the paper's pipeline (no geometry) would take them. A rhombus is a square
  // turned about its diagonal as weak perspective sees it: only the perspective, about a pixel
  // here and less than hand-fitted LEDs' placement noise, tells them apart, so only the metric
  // check alone refuses it.
  sim::CameraRenderer r{vision::CameraModel{}};
  for (int layout = 0; layout < 3; ++layout) {
    sim::RenderScene scene;
    scene.conditions.noise_sigma = 2.0;
    const std::array<Eigen::Vector2d, 4> rect{Eigen::Vector2d(-0.07, -0.035), Eigen::Vector2d(0.07, -0.035),
                                              Eigen::Vector2d(0.07, 0.035), Eigen::Vector2d(-0.07, 0.035)};
    const std::array<Eigen::Vector2d, 4> rhombus{Eigen::Vector2d(0.0, -0.03), Eigen::Vector2d(0.06, 0.0),
                                                 Eigen::Vector2d(0.0, 0.03), Eigen::Vector2d(-0.06, 0.0)};
    const std::array<Eigen::Vector2d, 4> kite{Eigen::Vector2d(0.0, -0.05), Eigen::Vector2d(0.035, 0.0),
                                              Eigen::Vector2d(0.0, 0.02), Eigen::Vector2d(-0.035, 0.0)};
    for (const auto& p : layout == 0 ? rect : layout == 1 ? kite : rhombus) {
      sim::RenderLed led;
      led.p_world = Eigen::Vector3d(p.x(), p.y(), 0.5);
      led.normal_world = -Eigen::Vector3d::UnitZ();
      scene.leds.push_back(led);
    }
    cv::Mat img;
    r.render(scene, Eigen::Isometry3d::Identity(), 9, img);
    vision::LedDetectorParams p;
    p.tracking = false;
    if (layout == 2) p.square_reprojection_sigmas = 0.0;  // the metric check alone
    vision::LedDetector d(vision::CameraModel{}, p);
    const auto res = d.detect(img);
    EXPECT_FALSE(res.found) << layout;
    EXPECT_EQ(res.reason, vision::DetectReason::kNotASquare) << layout;
    EXPECT_EQ(res.candidates, 4);
  }
}

TEST(LedDetector, FindsSmallFarSquaresOfHandFittedLedsAtTheImageEdge) {
  // The head camera's view of a lower valve at the top of its image (lock-step trials 51, 52,
  // 57, 75 of the paper scene): a square ~35 px across, about 1 m away and 35-40 deg off-axis,
  // its LEDs fitted by hand (1.5 mm per axis, as the scene's placement_error), the panel's edge
  // running between them. The exact homography of such a small square is mostly pixel noise:
  // the metric misfit refused about one valve in seven even at the head's tolerance.
  const std::uint64_t seed = 4051;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  sim::CameraRenderer r{vision::CameraModel{}};
  vision::LedDetectorParams p;
  p.tracking = false;
  p.square_tolerance = 0.6;  // etc/valved.yaml: vision.head_square_tolerance
  vision::LedDetector d(vision::CameraModel{}, p);
  const int frames = 80;
  int found = 0;
  cv::Mat img;
  for (int i = 0; i < frames; ++i) {
    ValveFrameSpec s;
    // In gcc's order, the last argument first (ordered_draw.hpp says why).
    const double u6 = u(rng), u5 = u(rng), u4 = u(rng), u3 = u(rng), u2 = u(rng), u1 = u(rng);
    s.T_cam_valve = valve_pose(0.9 + 0.15 * u1, 0.4 * (2 * u2 - 1), -(0.6 + 0.08 * u3), 0.3 + 0.5 * u4,
                               2 * M_PI * u5, 2 * M_PI * u6);
    s.led_bgr = u(rng) < 0.5 ? kGreen : kRed;
    s.conditions.noise_sigma = 2.0;
    s.conditions.blur_sigma_px = 0.5;
    s.panel = false;
    add_placement_errors(s, rng, 0.0015);
    sim::RenderScene scene = make_valve_scene(s);
    sim::RenderPanel panel;  // its edge across the wheel, just below the centre
    panel.T_world_panel =
        s.T_cam_valve * Eigen::Translation3d(0.0, -0.25 + 0.03 * (2 * u(rng) - 1), -s.panel_behind);
    panel.width_m = 0.5;
    panel.height_m = 0.5;
    panel.bgr = Eigen::Vector3d(150, 155, 160);
    scene.panels.push_back(panel);
    r.render(scene, Eigen::Isometry3d::Identity(), seed * 100 + static_cast<std::uint64_t>(i), img);
    const auto truth = truth_px(r, s);
    const auto res = d.detect(img);
    if (!res.found) continue;
    ++found;
    EXPECT_LT(match_error(res.points, truth), 1.5) << "seed " << seed << " frame " << i;
  }
  std::printf("small far squares: found %d/%d\n", found, frames);
  EXPECT_GE(found, frames - 1) << "seed " << seed;
}

TEST(LedDetector, WrongSizeOrTypeIsBadImage) {
  auto d = make_detector(vision::DetectorMode::kFast);
  EXPECT_EQ(d.detect(cv::Mat()).reason, vision::DetectReason::kBadImage);
  EXPECT_EQ(d.detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0))).reason, vision::DetectReason::kBadImage);
  EXPECT_EQ(d.detect(cv::Mat(800, 1280, CV_8UC1, cv::Scalar(0))).reason, vision::DetectReason::kBadImage);
}

TEST(LedDetector, TracksInAWindowAfterASuccessAndAgreesWithFullSearch) {
  sim::CameraRenderer r{vision::CameraModel{}};
  auto tracker = make_detector(vision::DetectorMode::kFast, true);
  auto full = make_detector(vision::DetectorMode::kFast, false);
  cv::Mat img;
  for (int i = 0; i < 6; ++i) {
    ValveFrameSpec s;  // the valve drifts across the image
    s.T_cam_valve = valve_pose(0.5, -0.1 + 0.01 * i, 0.05, 0.4, 0.3, 0.1 * i);
    r.render(make_valve_scene(s), Eigen::Isometry3d::Identity(), 40 + i, img);
    const auto t = tracker.detect(img);
    const auto f = full.detect(img);
    ASSERT_TRUE(t.found);
    ASSERT_TRUE(f.found);
    EXPECT_EQ(t.tracked, i > 0);
    EXPECT_LT(match_error(t.points, f.points), 1e-9);
  }
  // The valve vanishes: the tracker falls back to the full frame and reports not found.
  cv::Mat black(800, 1280, CV_8UC3, cv::Scalar(20, 20, 20));
  EXPECT_FALSE(tracker.detect(black).found);
}

TEST(LedDetector, FastModeDoesNotAllocateAfterConstruction) {
  sim::CameraRenderer r{vision::CameraModel{}};
  std::mt19937_64 rng(77);
  std::vector<cv::Mat> frames;
  for (auto c : {Condition::kClean, Condition::kBrighterDistractors, Condition::kReflections}) {
    const Frame f = make_frame(c, rng);
    cv::Mat img;
    r.render(f.scene, Eigen::Isometry3d::Identity(), 5, img);
    frames.push_back(img);
  }
  frames.emplace_back(800, 1280, CV_8UC3, cv::Scalar(255, 255, 255));
  auto tracking = make_detector(vision::DetectorMode::kFast, true);
  testing_support::AllocationScope scope;
  int found = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (const auto& img : frames) found += tracking.detect(img).found ? 1 : 0;
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_GE(found, 4);
}
