// A specular glare over or beside one LED (the failure of a lock-step trial: the left hand
// camera's looking pose, a panel highlight swallowing one LED). Frames rendered by the
// simulator's renderer with known LED positions; the fast detector must find the four LEDs in
// nearly every frame where the swallowed LED's core still shows, and must never return a wrong
// set in any frame.

#include <algorithm>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "valve_frames.hpp"
#include "vision/led_detector.hpp"

using namespace testing_support;

namespace {

using testing_support::match_error;

struct GlareFrame {
  sim::RenderScene scene;
  ValveFrameSpec spec;
  int led = 0;  ///< the LED the glare is placed at
};

/// Where the ray through pixel px meets the plane through p0 with normal n (camera frame).
Eigen::Vector3d on_plane(const Eigen::Vector2d& px, const Eigen::Vector3d& p0, const Eigen::Vector3d& n) {
  const vision::CameraModel k;
  const Eigen::Vector3d ray((px.x() - k.cx) / k.fx, (px.y() - k.cy) / k.fy, 1.0);
  return ray * (n.dot(p0) / n.dot(ray));
}

GlareFrame make_glare_frame(std::mt19937_64& rng, const sim::CameraRenderer& r) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  GlareFrame f;
  f.spec.T_cam_valve = random_valve_pose(rng);
  f.spec.led_bgr = u(rng) < 0.5 ? kRed : kGreen;
  f.spec.conditions.noise_sigma = 1.5 + 2.5 * u(rng);
  f.spec.conditions.blur_sigma_px = 0.3 + 0.6 * u(rng);
  f.scene = make_valve_scene(f.spec);
  f.led = static_cast<int>(4 * u(rng)) % 4;
  const Eigen::Vector3d led = led_points_cam(f.spec)[static_cast<std::size_t>(f.led)];
  Eigen::Vector2d led_px;
  r.project_cam(led, led_px);

  // A glare of the panel's or the wheel's paint: round spot to long streak, its centre placed
  // in the image so that the LED falls on its body, its edge or just beside it.
  sim::RenderReflection g;
  g.radius_m = 0.005 + 0.015 * u(rng);
  g.elongation = u(rng) < 0.3 ? 1.0 : 1.5 + 4.0 * u(rng);
  g.angle_rad = M_PI * u(rng);
  g.intensity = 0.8 + 1.2 * u(rng);
  const double ss = std::max(0.7, r.intrinsics().fx * g.radius_m / led.z() / 1.5);
  const double sl = ss * g.elongation;
  const double along = sl * (4.4 * u(rng) - 2.2), across = ss * (3.0 * u(rng) - 1.5);
  const Eigen::Vector2d off(along * std::cos(g.angle_rad) - across * std::sin(g.angle_rad),
                            along * std::sin(g.angle_rad) + across * std::cos(g.angle_rad));
  const Eigen::Vector3d n = f.spec.T_cam_valve.linear().col(2);
  g.p_world = on_plane(led_px + off, led + 0.002 * n, n);
  g.normal_world = n;
  f.scene.reflections.push_back(g);
  return f;
}

/// The fraction of an LED core's edge circle (just outside it) where the rest of the scene
/// leaves the core room to show: the darkest channel at least `headroom` below saturation.
double visible_edge(const cv::Mat& without_leds, const Eigen::Vector2d& c, double r_px, int headroom = 25) {
  int open = 0;
  constexpr int kSamples = 48;
  for (int i = 0; i < kSamples; ++i) {
    const double a = 2 * M_PI * i / kSamples;
    const int u = static_cast<int>(std::lround(c.x() + (r_px + 1.0) * std::cos(a)));
    const int v = static_cast<int>(std::lround(c.y() + (r_px + 1.0) * std::sin(a)));
    if (u < 0 || v < 0 || u >= without_leds.cols || v >= without_leds.rows) continue;
    const auto* p = without_leds.ptr<std::uint8_t>(v) + 3 * u;
    if (std::min({p[0], p[1], p[2]}) <= 255 - headroom) ++open;
  }
  return static_cast<double>(open) / kSamples;
}

/// Found / partly visible: the floor this test holds (see below).
constexpr double kFoundFloor = 0.75;

struct Tally {
  int frames = 0, visible = 0, visible_found = 0, hidden = 0, hidden_found = 0, recovered = 0, wrong = 0;
};

/// Renders `frames` glare frames and runs a fresh fast detector (no tracking) on each.
Tally run(std::uint64_t seed, int frames, double square_tolerance) {
  std::mt19937_64 rng(seed);
  sim::CameraRenderer renderer{vision::CameraModel{}};
  vision::LedDetectorParams p;
  p.tracking = false;
  p.square_tolerance = square_tolerance;
  vision::LedDetector det(vision::CameraModel{}, p);
  Tally t;
  cv::Mat img, bare;
  for (int i = 0; i < frames; ++i) {
    const GlareFrame f = make_glare_frame(rng, renderer);
    renderer.render(f.scene, Eigen::Isometry3d::Identity(), seed * 1000 + i, img);
    // The same scene without its LEDs and without noise: how much of each core can show.
    sim::RenderScene bare_scene = f.scene;
    bare_scene.leds.clear();
    bare_scene.conditions.noise_sigma = 0.0;
    renderer.render(bare_scene, Eigen::Isometry3d::Identity(), 0, bare);
    const auto pts = led_points_cam(f.spec);
    std::array<Eigen::Vector2d, 4> truth;
    double target = 0.0, others = 1.0;
    for (int k = 0; k < 4; ++k) {
      renderer.project_cam(pts[k], truth[k]);
      const double r_px = std::max(1.0, renderer.intrinsics().fx * f.spec.led_radius / pts[k].z());
      const double vis = visible_edge(bare, truth[k], r_px);
      if (k == f.led) {
        target = vis;
      } else {
        others = std::min(others, vis);
      }
    }
    ++t.frames;
    const vision::LedDetection d = det.detect(img);
    // Partly visible: a third of the swallowed core's edge shows and the other three are clear.
    const bool visible = target >= 1.0 / 3.0 && others >= 0.9;
    (visible ? t.visible : t.hidden) += 1;
    if (!d.found) {
      if (visible) {
        std::printf("  missed frame %d: seed %llu, led %d, edge shown %.2f, reason %s, candidates %d\n", i,
                    static_cast<unsigned long long>(seed), f.led, target, vision::to_string(d.reason),
                    d.candidates);
      }
      continue;
    }
    (visible ? t.visible_found : t.hidden_found) += 1;
    t.recovered += d.recovered ? 1 : 0;
    const double err = match_error(d.points, truth);
    if (err > 2.0) {
      ++t.wrong;
      ADD_FAILURE() << "wrong LEDs (" << err << " px) in frame " << i << ", seed " << seed << ", led "
                    << f.led << ", edge shown " << target << ", recovered " << d.recovered;
    }
  }
  std::printf(
      "glare (seed %llu, tolerance %.2f): %d frames; core partly visible %d, found %d; hidden %d, "
      "found %d; recovered %d; wrong %d\n",
      static_cast<unsigned long long>(seed), square_tolerance, t.frames, t.visible, t.visible_found, t.hidden,
      t.hidden_found, t.recovered, t.wrong);
  return t;
}

}  // namespace

TEST(LedGlare, FindsTheLedsWhereTheCoreShowsAndIsNeverWrong) {
  // The detector's default tolerance and the hand cameras' configured one (etc/valved.yaml), and
  // a second scene set.
  struct Case {
    std::uint64_t seed;
    double tol;
  };
  for (const Case c : {Case{4242, 0.25}, Case{4242, 0.4}, Case{7, 0.25}}) {
    const Tally t = run(c.seed, 400, c.tol);
    EXPECT_EQ(t.wrong, 0) << "seed " << c.seed << ", tolerance " << c.tol;
    ASSERT_GT(t.visible, 200) << "the generator must mostly place the glare where the core shows";
    EXPECT_GT(t.hidden, 20) << "the generator must also hide cores wholly";
    // The target is 0.99 of the partly visible frames; what the detector reaches today
    // (0.82 and 0.78 on these sets; 0.39 and 0.41 before the recovery measured edges against the
    // glare's pedestal and weighed the cores' sizes; the detector before this test: 0.59 with 22
    // wrong sets in 400) is held here so that it does not fall back.
    EXPECT_GE(t.visible_found, kFoundFloor * t.visible) << "seed " << c.seed << ", tolerance " << c.tol;
  }
}
