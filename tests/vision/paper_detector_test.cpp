// The paper's detector (sec. 3.1, DetectorMode::kPaper) on the paper scene's hand-camera frames:
// every valve of etc/scenes/paper.yaml lit alone, seen from 0.2-0.45 m (the zoom distance d of
// step 3 is 0.25 m), up to 30 deg off its axis, any roll, with the scene's glare and lamps.
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "ordered_draw.hpp"
#include "paper_scene_views.hpp"
#include "valve_frames.hpp"
#include "vision/led_detector.hpp"

using namespace testing_support;

namespace {

using testing_support::match_error;

constexpr std::uint64_t kSeed = 2015;
constexpr double kMaxCentroidErrorPx = 3.0;

struct Rates {
  int views = 0;                 // frames with all four LEDs in view and drawn
  int correct = 0;               // found, each centroid within kMaxCentroidErrorPx of the truth
  std::array<int, 5> reasons{};  // by vision::DetectReason

  double rate() const { return views > 0 ? static_cast<double>(correct) / views : 0.0; }
};

// Runs the paper detector with `params` over the same 96 views each call (12 per valve), with
// the scene's sensor noise or, when noise_sigma >= 0, that much.
Rates paper_rates(const vision::LedDetectorParams& params, double noise_sigma = -1.0) {
  PaperSceneViews scene(kSeed);
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  vision::LedDetector detector(vision::CameraModel{}, params);
  Rates r;
  cv::Mat img;
  constexpr int kViewsPerValve = 12;
  for (int v = 0; v < scene.valve_count(); ++v) {
    scene.light(v);
    const Eigen::Isometry3d wheel = scene.wheel();
    for (int k = 0; k < kViewsPerValve; ++k) {
      const double distance = 0.2 + 0.25 * (k + u(rng)) / kViewsPerValve;
      const double off_axis = 0.52 * std::sqrt(u(rng)), azimuth = 2 * M_PI * u(rng);
      const Eigen::Vector3d dir =
          wheel.linear() * Eigen::Vector3d(std::sin(off_axis) * std::cos(azimuth),
                                           std::sin(off_axis) * std::sin(azimuth), std::cos(off_axis));
      // The wheel's centre up to 3 cm off the optical axis.
      const Eigen::Vector2d jitter = valved_test::draw2(u, rng);
      const Eigen::Vector3d aim =
          wheel * Eigen::Vector3d(0.03 * (2 * jitter.x() - 1), 0.03 * (2 * jitter.y() - 1), 0.0);
      const Eigen::Isometry3d cam =
          PaperSceneViews::look_at(wheel.translation() + distance * dir, aim, 2 * M_PI * u(rng));
      const std::uint64_t frame_seed = kSeed * 1000 + static_cast<std::uint64_t>(v * 100 + k);
      const SceneView view = scene.render(cam, frame_seed, img, noise_sigma);
      if (!view.all_visible) continue;
      ++r.views;
      const vision::LedDetection d = detector.detect(img);
      ++r.reasons[static_cast<std::size_t>(d.reason)];
      if (!d.found) continue;
      const double err = match_error(d.points, view.truth);
      r.correct += err < kMaxCentroidErrorPx;
      if (err >= kMaxCentroidErrorPx) std::printf("valve %d view %d: found, %.1f px off\n", v, k, err);
    }
  }
  return r;
}

vision::LedDetectorParams paper_params(int blur_kernel_px) {
  vision::LedDetectorParams p;
  p.mode = vision::DetectorMode::kPaper;
  p.tracking = false;
  p.paper_blur_kernel_px = blur_kernel_px;
  return p;
}

void print(const char* what, const Rates& r) {
  std::printf("%s: correct %d/%d (%.3f); fewer_than_four %d, ambiguous %d, not_a_square %d\n", what,
              r.correct, r.views, r.rate(),
              r.reasons[static_cast<std::size_t>(vision::DetectReason::kFewerThanFour)],
              r.reasons[static_cast<std::size_t>(vision::DetectReason::kAmbiguous)],
              r.reasons[static_cast<std::size_t>(vision::DetectReason::kNotASquare)]);
}

const int kDefaultKernel = vision::LedDetectorParams{}.paper_blur_kernel_px;

}  // namespace

TEST(PaperDetector, FindsUnoccludedGreenLedsOnThePaperScenesHandFrames) {
  const Rates r = paper_rates(paper_params(kDefaultKernel));
  print("paper detector, scene noise, Gaussian before Canny", r);
  print("paper detector, scene noise, cv::Canny alone     ", paper_rates(paper_params(0)));
  // Nearly every view shows all four LEDs, so the rate is over nearly all 96 frames.
  EXPECT_GE(r.views, 80) << "seed " << kSeed;
  EXPECT_GE(r.rate(), 0.9) << "seed " << kSeed;
}

TEST(PaperDetector, ItsGaussianKeepsHeavySensorNoiseFromBreakingTheContours) {
  // The same views with 12 grey levels of sensor noise (a dim panel at high gain): Canny on the
  // raw V channel finds edges in the noise, whose small closed contours pass step 4 as LEDs.
  constexpr double kNoise = 12.0;
  const Rates smoothed = paper_rates(paper_params(kDefaultKernel), kNoise);
  const Rates raw = paper_rates(paper_params(0), kNoise);
  print("paper detector, noise 12, Gaussian before Canny", smoothed);
  print("paper detector, noise 12, cv::Canny alone     ", raw);
  EXPECT_GE(smoothed.views, 80) << "seed " << kSeed;
  EXPECT_GE(smoothed.rate(), 0.9) << "seed " << kSeed;
  EXPECT_LT(raw.rate(), 0.5) << "seed " << kSeed << ": the noise no longer tests the smoothing";
}
