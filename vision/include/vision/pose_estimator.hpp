#pragma once
/// vision::PoseEstimator: the valve pose in the camera frame from the four coplanar LEDs
/// (sec. 3.2), ordered as LedDetection gives them. The model square (valve frame, z toward the
/// camera): top-left (-s/2, s/2, 0), top-right (s/2, s/2, 0), bottom-right (s/2, -s/2, 0),
/// bottom-left (-s/2, -s/2, 0).
///
/// Methods:
/// - kIppeSquare (default): OpenCV's SOLVEPNP_IPPE_SQUARE, both solutions of the planar
///   two-fold ambiguity kept, optionally refined (Levenberg-Marquardt); a solution whose LEDs
///   would face away from the camera is dropped; of the rest the better reprojection wins
///   unless the two fit almost equally well ("ambiguous"), when the one nearer the previous
///   estimate (or a given prior normal) wins. With neither, the better fit is kept: the mirror
///   pair straddles the line of sight, so "faces the camera" cannot choose between them.
///   OpenCV allocates inside solvePnP (small, per call).
/// - kCoplanarPosit: the paper's iterative coplanar method (Oberkampf, DeMenthon and Davis
///   1996), both branches followed, the better kept by the same rules. With virtual_camera the
///   image points are first rotated to a virtual camera looking straight at the LEDs, which
///   keeps POSIT's scaled-orthographic start accurate far off-axis. Allocation-free.

#include <array>

#include "vision/camera_model.hpp"
#include "vision/valve_pose.hpp"

namespace vision {

enum class PoseMethod { kIppeSquare, kCoplanarPosit };

struct PoseEstimatorParams {
  PoseMethod method = PoseMethod::kIppeSquare;
  double square_side_m = 0.0707;  ///< side of the LEDs' square
  double led_front_m = 0.0;       ///< LEDs in front of the wheel mid-plane (moves position back)
  bool refine = true;             ///< IPPE: LM refinement of both solutions
  bool virtual_camera = true;     ///< POSIT: rotate to a camera centred on the target
  int posit_iterations = 40;
  double ambiguity_ratio = 1.6;      ///< the mirror solution within this error ratio of the best,
  double ambiguity_px = 0.5;         ///< or within this many px of it, is "ambiguous"
  double max_reprojection_px = 6.0;  ///< worse fits are rejected (valid = false)

  bool operator==(const PoseEstimatorParams&) const = default;
};

class PoseEstimator {
 public:
  /// Throws std::invalid_argument on a non-positive square side.
  PoseEstimator(const CameraModel& camera, const PoseEstimatorParams& params);

  /// Estimates the pose. `previous` (may be null): the last accepted pose of this valve, used to
  /// break the mirror ambiguity; `prior_normal_cam` (may be null): expected eta otherwise.
  /// Returns out.valid.
  bool estimate(const std::array<Eigen::Vector2d, 4>& px, ValvePose& out, const ValvePose* previous = nullptr,
                const Eigen::Vector3d* prior_normal_cam = nullptr) const;

  const PoseEstimatorParams& params() const { return params_; }

 private:
  struct Candidate {
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    double err = 1e9;
    bool ok = false;
  };
  void ippe(const std::array<Eigen::Vector2d, 4>& px, Candidate& a, Candidate& b) const;
  void posit(const std::array<Eigen::Vector2d, 4>& px, Candidate& a, Candidate& b) const;
  double rms_reprojection(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                          const std::array<Eigen::Vector2d, 4>& px) const;

  CameraModel camera_;
  PoseEstimatorParams params_;
  std::array<Eigen::Vector3d, 4> model_;
};

}  // namespace vision
