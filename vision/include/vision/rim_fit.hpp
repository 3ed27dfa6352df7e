#pragma once
/// vision::RimFitter: the wheel's plane and centre from its rim, a painted circle of known
/// radius, to remove the tilt that LED placement errors put into a four-point planar pose (the
/// paper's own failure, test 18, came from it).
///
/// Method. Starting from the LEDs' pose, the predicted rim is sampled along radial segments in
/// the wheel plane (rays near the LEDs, which sit on the spokes, are skipped); on each segment's
/// image the rim is the run of the paint's chroma, and its middle (between the half-maximum
/// crossings) is a point of the rim's centre line. The circle (centre c, unit normal n, radius
/// R known) is then fitted by Gauss-Newton on the 3D residual |X_i - c| - R, X_i the point's
/// viewing ray cut by the plane (n, c), with one robust trimming pass. Starting from the LEDs'
/// estimate picks the right one of the circle's two-fold ambiguity. The fused pose takes normal
/// and centre from the rim, the roll from the LEDs' rays cut by the LEDs' plane (led_front_m in
/// front of the rim's), whose four angles about the centre are averaged. Allocation-free, RT-safe.

#include <array>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "vision/camera_model.hpp"
#include "vision/valve_pose.hpp"

namespace vision {

struct RimFitParams {
  double rim_radius_m = 0.055;                       ///< rim centre-line radius
  double rim_thickness_m = 0.008;                    ///< painted width of the rim seen face-on
  std::array<double, 3> rim_bgr{40.0, 50.0, 160.0};  ///< paint colour (B, G, R), must have chroma
  double square_side_m = 0.0707;                     ///< LEDs' square: to place the LEDs' pose
  double led_front_m = 0.006;                        ///< LEDs in front of the rim's plane
  int rays = 96;                                     ///< radial segments around the wheel (<= 256)
  double led_exclusion_rad = 0.35;                   ///< rays this close to an LED's direction skipped
  double search_fraction = 0.35;                     ///< segment = R (1 +- this)
  double min_chroma = 20.0;                          ///< paint chroma of the rim's peak [levels]
  int min_points = 16;                               ///< rim points needed for a fit
  double max_rms_m = 0.0015;                         ///< fit residual accepted
  double max_normal_change_rad =
      0.40;  ///< the rim's normal this close to the LEDs' (a 5 mm LED error tilts them ~16 deg)
  double max_centre_change_m = 0.02;  ///< and its centre this close

  bool operator==(const RimFitParams&) const = default;
};

/// Diagnostics of the last fit.
struct RimFit {
  bool ok = false;
  int points = 0;      ///< rim points found
  int inliers = 0;     ///< points kept by the trimming
  double rms_m = 0.0;  ///< residual of the kept points
  Eigen::Vector3d centre_cam = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_cam = -Eigen::Vector3d::UnitZ();  ///< toward the camera
};

class RimFitter {
 public:
  static constexpr int kMaxRays = 256;

  /// Throws std::invalid_argument on a non-positive radius, a grey paint or too many rays.
  RimFitter(const CameraModel& camera, const RimFitParams& params);

  /// Refines `leds` (a valid pose from the LEDs `led_px` of this BGR frame, ordered as
  /// LedDetection gives them) into `out`: normal and centre from the rim; roll from the LEDs'
  /// directions about the rim's centre in its plane. False (out = leds) when the rim is not
  /// found well enough. Never throws; allocation-free.
  bool refine(const cv::Mat& bgr, const ValvePose& leds, const std::array<Eigen::Vector2d, 4>& led_px,
              ValvePose& out);

  const RimFit& last() const { return fit_; }
  const RimFitParams& params() const { return params_; }

 private:
  bool sample_rays(const cv::Mat& bgr, const ValvePose& leds);
  bool fit_circle(Eigen::Vector3d& c, Eigen::Vector3d& n);

  CameraModel camera_;
  RimFitParams params_;
  Eigen::Vector3d chroma_dir_;                   ///< unit chroma direction of the paint (B, G, R)
  std::array<Eigen::Vector3d, kMaxRays> ray_{};  ///< viewing rays (x/z, y/z, 1) of rim points
  std::array<bool, kMaxRays> keep_{};
  int n_ = 0;
  RimFit fit_;
};

}  // namespace vision
