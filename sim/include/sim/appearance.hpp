#pragma once
/// sim::Appearance: how the simulated camera draws what it sees, beyond the scene's geometry and
/// conditions: the LEDs' core and halo model, their housings, glints on the wheels, motion blur,
/// vignetting and signal-dependent noise. Vision must not depend on one renderer's look, so a
/// scene (etc/scenes/*.yaml, `appearance:`) or a test can vary it. The defaults reproduce the
/// renderer's original look exactly (every added effect off, the Gaussian halo at scale 1).

#include <Eigen/Core>

namespace sim {

/// The radial profile of a lit LED's (or a lamp's) coloured halo.
enum class HaloProfile {
  kGaussian,     ///< exp(-d^2 / 2 s^2): the original look
  kExponential,  ///< exp(-d / s): a long tail (diffusing lens, haze)
  kFlatTop,      ///< level until s, then a Gaussian fall of width s / 2 (a frosted cap)
};

struct Appearance {
  HaloProfile halo_profile = HaloProfile::kGaussian;
  double halo_width_scale = 1.0;  ///< multiplies every emitter's halo width
  /// The saturated core drawn for an LED: max(core_min_px, core_scale x projected radius). With
  /// led_radius 4 mm and the hand camera (f 402 px) at 0.3-0.8 m, core_scale 0.35-1 gives cores of
  /// 2-10 px across.
  double core_scale = 1.0;
  double core_min_px = 1.0;  ///< [px], radius

  /// A dark housing (a ring or short cylinder) around each LED, drawn before the LED's light;
  /// radius 0 = none. Its colour is shaded like the surfaces and hazed by depth.
  double housing_radius_m = 0.0;
  Eigen::Vector3d housing_bgr{45.0, 45.0, 50.0};

  /// Specular glints on every wheel's rim: short streaks along the rim tangent at angles fixed per
  /// wheel (a hash of glint_seed and the wheel's index), so they stay put across frames.
  int glints_per_wheel = 0;
  double glint_intensity = 1.0;   ///< peak, 1 = saturating
  double glint_length_px = 10.0;  ///< the streak's half-length (Gaussian sigma along it) [px]
  double glint_width_px = 1.2;    ///< across it [px]
  unsigned glint_seed = 0;

  /// Linear motion blur over the drawn part of the frame (a box along the angle), after optics.
  double motion_blur_px = 0.0;     ///< length [px]; below 1 = none
  double motion_blur_angle = 0.0;  ///< direction in the image, from +u toward +v [rad]

  /// Light dimmed by 1 - vignetting x (r / r_corner)^2 (r from the principal point) before the
  /// sensor clips it: surfaces per pixel, emitters by the gain at their centre.
  double vignetting = 0.0;
  /// Shot noise: the noise variance grows by shot_noise x the pixel's level [grey levels^2 per
  /// level], on top of the scene's noise_sigma (which then is the read noise).
  double shot_noise = 0.0;

  bool operator==(const Appearance&) const = default;
};

}  // namespace sim
