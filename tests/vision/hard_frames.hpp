#pragma once
/// Test support: the hard frame split. One seed draws one frame of a single valve from diverse
/// appearance (sim::Appearance: halo profiles and widths, 2-10 px cores, housings, rim glints,
/// motion blur, vignetting, shot noise) and conditions (green, red, white or amber LEDs, haze to
/// 0.2, noise and blur up to etc/scenes/harsh.yaml's, lamps, LED-sized lights of the LED colour,
/// glare streaks near the wheel, tilts to 40 deg, 4 or 5 spokes, thick rims). Most frames show
/// all four LEDs; the rest show a dark valve or one with LEDs hidden by an occluder, where no
/// valve may be reported.
///
/// Seeds below kHardTestSplit are the dev split (tune on them); seeds from it on are the test
/// split, which only the benchmark reports.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "sim/camera_renderer.hpp"
#include "valve_frames.hpp"

namespace testing_support {

inline constexpr std::uint64_t kHardTestSplit = 100000;

struct HardFrame {
  enum Kind { kVisible, kDark, kOccluded };
  Kind kind = kVisible;
  ValveFrameSpec spec;
  sim::RenderScene scene;
  std::array<Eigen::Vector2d, 4> truth{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                       Eigen::Vector2d::Zero(),
                                       Eigen::Vector2d::Zero()};  ///< the LED centres' pixels
};

inline const Eigen::Vector3d kWhite{235.0, 245.0, 255.0};
inline const Eigen::Vector3d kAmber{20.0, 150.0, 255.0};

/// The frame of `seed` (not yet rendered: render(frame.scene, identity, seed, img)). Visible
/// frames keep every LED 24 px inside the image and clear of lamps' cores.
inline HardFrame make_hard_frame(std::uint64_t seed, const vision::CameraModel& cam) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto range = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  HardFrame f;
  const double k = u(rng);
  f.kind = k < 0.7 ? HardFrame::kVisible : (k < 0.85 ? HardFrame::kDark : HardFrame::kOccluded);

  ValveFrameSpec& s = f.spec;
  const sim::CameraRenderer projector(cam);
  for (int attempt = 0; attempt < 100; ++attempt) {
    s.T_cam_valve = random_valve_pose(rng, 0.45, 0.3, 0.8, 40.0 * M_PI / 180.0);
    const auto p = led_points_cam(s);
    bool inside = true;
    for (int i = 0; i < 4; ++i) {
      Eigen::Vector2d px;
      inside = inside && projector.project_cam(p[static_cast<std::size_t>(i)], px) && px.x() > 24 &&
               px.y() > 24 && px.x() < cam.width - 24 && px.y() < cam.height - 24;
    }
    if (inside) break;
  }
  const std::array<Eigen::Vector3d, 4> colours{kGreen, kRed, kWhite, kAmber};
  s.led_bgr = colours[static_cast<std::size_t>(rng() % 4)];
  s.led_intensity = range(0.8, 1.3);
  s.lit = f.kind != HardFrame::kDark;
  s.wheel_bgr = Eigen::Vector3d(range(20, 90), range(20, 90), range(60, 180));
  add_placement_errors(s, rng, 0.0015);
  sim::RenderConditions& c = s.conditions;
  c.ambient = range(0.4, 0.7);
  c.exposure = range(0.85, 1.2);
  c.noise_sigma = range(1.0, 5.0);
  c.blur_sigma_px = range(0.0, 1.2);
  c.haze = u(rng) < 0.5 ? 0.0 : range(0.0, 0.2);

  f.scene = make_valve_scene(s);
  sim::RenderScene& scene = f.scene;
  sim::RenderWheel& w = scene.wheels.front();
  w.spoke_count = u(rng) < 0.5 ? 4 : 5;
  w.rim_thickness_m = range(0.008, 0.016);

  sim::Appearance& a = scene.appearance;
  a.halo_profile = static_cast<sim::HaloProfile>(rng() % 3);
  a.halo_width_scale = range(0.7, 1.6);
  a.core_scale = range(0.35, 1.0);
  if (u(rng) < 0.5) a.housing_radius_m = range(0.007, 0.011);
  if (u(rng) < 0.6) {
    a.glints_per_wheel = 1 + static_cast<int>(rng() % 4);
    a.glint_intensity = range(0.6, 1.5);
    a.glint_length_px = range(2.0, 6.0);  // short streaks
    a.glint_width_px = range(0.8, 2.0);
    a.glint_seed = static_cast<unsigned>(rng() & 0xffff);
  }
  if (u(rng) < 0.5) {
    a.motion_blur_px = range(1.0, 6.0);
    a.motion_blur_angle = range(0.0, M_PI);
  }
  a.vignetting = range(0.0, 0.4);
  a.shot_noise = u(rng) < 0.5 ? 0.0 : range(0.0, 1.0);

  // Lamps (larger, brighter than the LEDs) and LED-sized lights of the LED's colour, 12-30 cm
  // from the wheel centre: near, but not on top of the LEDs.
  const int lamps = static_cast<int>(rng() % 3), small = static_cast<int>(rng() % 4);
  for (int i = 0; i < lamps + small; ++i) {
    sim::RenderLight l;
    const double ang = 2 * M_PI * u(rng), rr = range(0.12, 0.3);
    l.p_world = s.T_cam_valve * Eigen::Vector3d(rr * std::cos(ang), rr * std::sin(ang), range(0.0, 0.05));
    if (i < lamps) {
      l.radius_m = range(0.006, 0.012);
      l.intensity = range(1.5, 3.0);
      l.bgr = u(rng) < 0.5 ? s.led_bgr : Eigen::Vector3d(220, 240, 255);
    } else {
      l.radius_m = range(0.003, 0.005);
      l.intensity = range(0.8, 1.3);
      l.bgr = s.led_bgr;
    }
    scene.lights.push_back(l);
  }
  // Glare streaks on the panel around the wheel, 7-15 cm from its centre.
  const int streaks = static_cast<int>(rng() % 4);
  for (int i = 0; i < streaks; ++i) {
    sim::RenderReflection r;
    const double ang = 2 * M_PI * u(rng), rr = range(0.07, 0.15);
    r.p_world = s.T_cam_valve * Eigen::Vector3d(rr * std::cos(ang), rr * std::sin(ang), -0.079);
    r.normal_world = s.T_cam_valve.linear().col(2);
    r.radius_m = range(0.003, 0.01);
    r.elongation = range(1.0, 6.0);
    r.angle_rad = range(0.0, M_PI);
    r.intensity = range(0.8, 1.5);
    scene.reflections.push_back(r);
  }
  // Occluded: one or two LEDs behind a small grey card between them and the camera.
  const auto pts = led_points_cam(s);
  if (f.kind == HardFrame::kOccluded) {
    const int hidden = 1 + static_cast<int>(rng() % 2);
    const int first = static_cast<int>(rng() % 4);
    for (int h = 0; h < hidden; ++h) {
      const Eigen::Vector3d& p = pts[static_cast<std::size_t>((first + h) % 4)];
      sim::RenderPanel card;
      const Eigen::Vector3d at = range(0.5, 0.8) * p;
      card.T_world_panel = Eigen::Translation3d(at) * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
      card.width_m = card.height_m = range(0.012, 0.025) * at.z() / p.z() + 0.004;
      card.bgr = Eigen::Vector3d::Constant(range(60, 160));
      scene.panels.push_back(card);
    }
  }
  for (int i = 0; i < 4; ++i)
    projector.project_cam(pts[static_cast<std::size_t>(i)], f.truth[static_cast<std::size_t>(i)]);
  return f;
}

}  // namespace testing_support
