#pragma once
/// Test support: single-valve frames with known ground truth, rendered by the simulator's
/// camera renderer. The world frame is the camera frame (T_world_cam = identity), so the valve
/// pose given here is the ground truth the vision module must recover.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "../common/ordered_draw.hpp"  // bench/vision includes this file too
#include "sim/camera_renderer.hpp"
#include "sim/render_scene.hpp"

namespace testing_support {

/// Largest distance from a detected LED to its nearest true one [px]; 1e9 if two detected LEDs
/// share a true one.
inline double match_error(const std::array<Eigen::Vector2d, 4>& det,
                          const std::array<Eigen::Vector2d, 4>& truth) {
  double worst = 0.0;
  std::array<int, 4> used{};
  for (const auto& d : det) {
    int best = 0;
    for (int i = 1; i < 4; ++i) {
      if ((truth[i] - d).norm() < (truth[best] - d).norm()) best = i;
    }
    if (used[best]++) return 1e9;
    worst = std::max(worst, (truth[best] - d).norm());
  }
  return worst;
}

inline const Eigen::Vector3d kRed{40.0, 40.0, 255.0};
inline const Eigen::Vector3d kGreen{60.0, 255.0, 40.0};

/// One valve on a panel, seen by a camera.
struct ValveFrameSpec {
  Eigen::Isometry3d T_cam_valve = Eigen::Isometry3d::Identity();  ///< +z of the valve faces the camera
  double led_radius_on_wheel = 0.05;  ///< LED distance from the centre [m] (square side 0.0707)
  double led_angle0 = 0.0;            ///< first LED's angle in the valve plane
  double led_front = 0.006;           ///< LEDs stand this far in front of the wheel plane
  double led_radius = 0.004;
  Eigen::Vector3d led_bgr = kRed;
  double led_intensity = 1.0;
  bool lit = true;
  bool panel = true;
  double panel_behind = 0.08;  ///< wheel mid-plane in front of the panel [m]
  bool wheel = true;
  Eigen::Vector3d wheel_bgr{60.0, 60.0, 170.0};  ///< paint (the paper scene's: 40, 50, 160)
  std::array<Eigen::Vector3d, 4> led_offsets{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                             Eigen::Vector3d::Zero(),
                                             Eigen::Vector3d::Zero()};  ///< placement errors, valve frame [m]
  sim::RenderConditions conditions{};
};

/// The four LED centres in the camera frame.
inline std::array<Eigen::Vector3d, 4> led_points_cam(const ValveFrameSpec& s) {
  std::array<Eigen::Vector3d, 4> p;
  for (int k = 0; k < 4; ++k) {
    const double a = s.led_angle0 + k * M_PI / 2;
    p[static_cast<std::size_t>(k)] =
        s.T_cam_valve * (Eigen::Vector3d(s.led_radius_on_wheel * std::cos(a),
                                         s.led_radius_on_wheel * std::sin(a), s.led_front) +
                         s.led_offsets[static_cast<std::size_t>(k)]);
  }
  return p;
}

/// Adds the valve (panel, wheel, LEDs) to a scene whose world frame is the camera frame.
inline void add_valve(sim::RenderScene& scene, const ValveFrameSpec& s) {
  if (s.panel) {
    sim::RenderPanel panel;
    panel.T_world_panel = s.T_cam_valve * Eigen::Translation3d(0, 0, -s.panel_behind);
    panel.width_m = 0.5;
    panel.height_m = 0.4;
    panel.bgr = Eigen::Vector3d(140, 145, 150);
    scene.panels.push_back(panel);
  }
  if (s.wheel) {
    sim::RenderWheel wheel;
    wheel.T_world_valve = s.T_cam_valve;
    wheel.spoke_angle0_rad = s.led_angle0;
    wheel.bgr = s.wheel_bgr;
    scene.wheels.push_back(wheel);
  }
  const auto pts = led_points_cam(s);
  for (const auto& p : pts) {
    sim::RenderLed led;
    led.p_world = p;
    led.normal_world = s.T_cam_valve.linear().col(2);
    led.radius_m = s.led_radius;
    led.bgr = s.led_bgr;
    led.lit = s.lit;
    led.intensity = s.led_intensity;
    scene.leds.push_back(led);
  }
}

/// Per-axis Gaussian LED placement errors of the given sigma (the paper scene: 1.5 mm).
inline void add_placement_errors(ValveFrameSpec& s, std::mt19937_64& rng, double sigma_m) {
  std::normal_distribution<double> g(0.0, sigma_m);
  for (auto& o : s.led_offsets) o = valved_test::draw3(g, rng);
}

inline sim::RenderScene make_valve_scene(const ValveFrameSpec& s) {
  sim::RenderScene scene;
  scene.conditions = s.conditions;
  scene.conditions.light_dir_world = Eigen::Vector3d(0.3, -1.0, -1.0);  // above and behind the camera
  add_valve(scene, s);
  return scene;
}

/// A valve pose in front of the camera: centre at distance `range` along a ray at (ax, ay) rad
/// off the optical axis, wheel tilted by `tilt` about an in-plane axis at angle `tilt_dir`, then
/// rolled by `roll` about its axis. The wheel faces the camera (+z toward it) before tilting.
inline Eigen::Isometry3d valve_pose(double range, double ax, double ay, double tilt, double tilt_dir,
                                    double roll) {
  const Eigen::Vector3d ray = Eigen::Vector3d(std::tan(ax), std::tan(ay), 1.0).normalized();
  // Facing the camera: valve z = -ray. Build a frame with valve x roughly along camera x.
  const Eigen::Vector3d z = -ray;
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - z * z.x();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  const Eigen::Vector3d tilt_axis = std::cos(tilt_dir) * x + std::sin(tilt_dir) * y;
  const Eigen::Matrix3d Rt = Eigen::AngleAxisd(tilt, tilt_axis).toRotationMatrix() * R;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Rt * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = range * ray;
  return T;
}

/// A random pose within the envelope: 0.3-0.8 m, tilts to 60 deg, any roll, the centre
/// within `max_off_axis` rad of the optical axis.
inline Eigen::Isometry3d random_valve_pose(std::mt19937_64& rng, double max_off_axis = 0.5,
                                           double range_min = 0.3, double range_max = 0.8,
                                           double max_tilt = 60.0 * M_PI / 180.0) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double range = range_min + (range_max - range_min) * u(rng);
  const double ax = (2 * u(rng) - 1) * max_off_axis, ay = (2 * u(rng) - 1) * max_off_axis * 0.7;
  const double tilt = max_tilt * std::sqrt(u(rng));
  const Eigen::Vector2d turn = valved_test::draw2(u, rng);
  return valve_pose(range, ax, ay, tilt, 2 * M_PI * turn.x(), 2 * M_PI * turn.y());
}

}  // namespace testing_support
