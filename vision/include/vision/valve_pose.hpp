#pragma once
/// vision::ValvePose: the valve in the camera frame and the angles of the paper's sec. 3.2.
///
/// Conventions (camera = OpenCV optical frame: x right, y down, z forward):
/// - position_cam: centre of the LEDs' square [m]. The LEDs stand a little in front of the
///   wheel's mid-plane; PoseEstimatorParams::led_front_m moves it back to the wheel centre.
/// - normal_cam (the paper's eta): unit normal of the LED plane pointing from the wheel TOWARD
///   the camera: normal_cam . position_cam < 0 for every wheel in view (normal_cam.z() < 0 unless far
///   off-axis and steeply tilted).
/// - alpha, eq. (1): acos(eta_yz . y_c) - pi/2; positive when eta tilts up in the image (-y_c).
/// - beta, eq. (2): acos(eta_xz . x_c) - pi/2; positive when eta tilts left in the image (-x_c).
/// - gamma: in the wheel plane, the angle of the LED nearest the camera's horizontal line, from
///   the camera's x axis projected on the plane, counter-clockwise as seen in the image, folded
///   into [0, pi). phi, eq. (3): pi/4 - gamma (gamma <= pi/2) or pi - (pi/4 + gamma); |phi| <= pi/4.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vision {

struct ValvePose {
  bool valid = false;
  Eigen::Matrix3d R_cam_valve = Eigen::Matrix3d::Identity();  ///< columns: square x, y, normal
  Eigen::Vector3d position_cam = Eigen::Vector3d::Zero();     ///< [m]
  Eigen::Vector3d normal_cam = -Eigen::Vector3d::UnitZ();     ///< eta, toward the camera
  double distance_m = 0.0;                                    ///< |position_cam|
  double alpha_rad = 0.0;                                     ///< pitch, eq. (1)
  double beta_rad = 0.0;                                      ///< yaw, eq. (2)
  double gamma_rad = 0.0;                                     ///< Fig. 5
  double phi_rad = 0.0;                                       ///< roll for the gripper, eq. (3)
  double reprojection_px = 0.0;                               ///< RMS over the four LEDs
  bool ambiguous = false;  ///< the mirror solution fitted almost as well; a prior chose
  bool from_rim = false;   ///< normal and centre from the rim (RimFitter), roll from the LEDs
};

/// alpha of eq. (1) from eta (camera frame). RT-safe.
double pitch_alpha(const Eigen::Vector3d& normal_cam);
/// beta of eq. (2) from eta (camera frame). RT-safe.
double yaw_beta(const Eigen::Vector3d& normal_cam);
/// phi of eq. (3) from gamma. RT-safe.
double roll_phi(double gamma_rad);
/// gamma (Fig. 5) from the LED offsets from the centre (camera frame) and eta. RT-safe.
double led_gamma(const Eigen::Vector3d* led_offsets_cam, int count, const Eigen::Vector3d& normal_cam);

/// Fills distance and the angles of a pose whose R_cam_valve and position_cam are set, for a
/// square of the given side (LEDs at its corners). RT-safe.
void complete_angles(ValvePose& pose, double square_side_m);

}  // namespace vision
