#pragma once
/// sim::RenderScene: what one camera frame shows, as flat world-frame primitives. The simulator
/// fills it from the true world state every frame (panels, wheels at their current angle, LEDs
/// lit or not, distractors, conditions); the vision tests fill it by hand from a known valve
/// pose. sim::CameraRenderer turns it into a BGR image.
///
/// Units: metres; colours are BGR in 0..255 (the surface's albedo, or an emitter's hue);
/// "world" is whatever frame T_world_cam is expressed in (the simulator uses the robot base).

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/appearance.hpp"

namespace sim {

/// A flat rectangle, centred on the origin of its frame, in the frame's z = 0 plane.
struct RenderPanel {
  Eigen::Isometry3d T_world_panel = Eigen::Isometry3d::Identity();  ///< +z = the front face
  double width_m = 0.6;                                             ///< along panel x
  double height_m = 0.6;                                            ///< along panel y
  Eigen::Vector3d bgr{150.0, 150.0, 150.0};                         ///< albedo, 0..255
};

/// A handwheel: rim (a tube), hub disc and straight spokes, all in the valve's x-y plane.
struct RenderWheel {
  Eigen::Isometry3d T_world_valve = Eigen::Isometry3d::Identity();  ///< +z = axis toward the robot
  double rim_radius_m = 0.055;                                      ///< rim centre-line radius
  double rim_thickness_m = 0.008;  ///< rim tube diameter (drawn as an annulus this wide)
  double hub_radius_m = 0.010;
  int spoke_count = 4;
  double spoke_angle0_rad = 0.0;  ///< first spoke's angle from valve x (include the wheel angle)
  double spoke_width_m = 0.008;
  Eigen::Vector3d bgr{60.0, 60.0, 170.0};  ///< paint, 0..255
};

/// An LED on a wheel. Lit: saturated white core plus a halo of its colour; unlit: a dim lens.
struct RenderLed {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();        ///< centre of the emitting disc
  Eigen::Vector3d normal_world = Eigen::Vector3d::UnitZ();  ///< facing direction (the wheel's +z)
  double radius_m = 0.004;                                  ///< emitting disc radius
  Eigen::Vector3d bgr{40.0, 40.0, 255.0};                   ///< hue of the halo (red, green, ...)
  bool lit = true;
  double intensity = 1.0;  ///< 1 saturates the core at normal incidence; above 1: brighter
};

/// A light that is not a valve LED (a lamp, an indicator): a distractor, possibly brighter and
/// larger than the LEDs, omnidirectional.
struct RenderLight {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  double radius_m = 0.01;
  Eigen::Vector3d bgr{255.0, 255.0, 255.0};  ///< halo hue
  double intensity = 1.5;                    ///< 1 just saturates the core
};

/// A specular highlight on a surface: an elliptical glare spot (a streak when elongated).
struct RenderReflection {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();        ///< centre of the glare
  Eigen::Vector3d normal_world = Eigen::Vector3d::UnitZ();  ///< the surface it lies on
  double radius_m = 0.02;                                   ///< half-size across the streak
  double elongation = 1.0;                                  ///< length / width of the glare (1: round spot)
  double angle_rad = 0.0;  ///< direction of the long axis in the image, from +u toward +v
  Eigen::Vector3d bgr{255.0, 255.0, 255.0};
  double intensity = 0.8;  ///< peak, 1 = saturating
};

/// Image-degrading conditions.
struct RenderConditions {
  double ambient = 0.6;  ///< scene illumination scale 0..1 (surfaces only, not emitters)
  Eigen::Vector3d light_dir_world{0.0, 0.0, 1.0};  ///< toward the key light (need not be unit)
  double exposure = 1.0;                           ///< gain on everything (surfaces and emitters)
  double noise_sigma = 2.0;                        ///< Gaussian sensor noise [grey levels]
  double blur_sigma_px = 0.0;                      ///< optical blur (0: none)
  double haze = 0.0;  ///< smoke/steam: fraction 0..1 of light lost per metre of depth
  Eigen::Vector3d haze_bgr{200.0, 200.0, 200.0};  ///< veil colour, 0..255
  double background_depth_m = 4.0;                ///< depth at which the background is hazed
};

/// Everything one frame shows.
struct RenderScene {
  std::vector<RenderPanel> panels;
  std::vector<RenderWheel> wheels;
  std::vector<RenderLed> leds;
  std::vector<RenderLight> lights;
  std::vector<RenderReflection> reflections;
  RenderConditions conditions;
  Appearance appearance;                             ///< how it is drawn (defaults: the original look)
  Eigen::Vector3d background_bgr{70.0, 75.0, 80.0};  ///< beyond all geometry, 0..255
};

}  // namespace sim
