#pragma once
/// The poses the procedure drives to (sec. 4): the looking position of step 2, the aligned
/// camera of step 3, and the gripper alignment of step 5, both as the paper writes it
/// (eqs. 4-6) and in the general geometric form the machine uses. Pure functions, RT-safe.

#include "fsm/outputs.hpp"
#include "kinematics/types.hpp"

namespace fsm {

/// A camera orientation "aligned with the base y-z plane" (sec. 4): looking along +x_base,
/// image right = -y_base, image down = -z_base.
Eigen::Matrix3d aligned_camera_rotation() noexcept;

/// Step 2: the camera at p_l = [r cos(theta), r sin(theta), z_l], level, looking along the
/// bearing theta (image right horizontal, image down = -z_base). At theta = 0 this is the paper's
/// camera "aligned with the base y-z plane"; turning it toward the bearing keeps a panel 35 deg to
/// the side in the middle of the image instead of at its edge. `pitch_rad` > 0 tilts the view
/// down: Baxter's wrist reaches a camera looking down at a panel far more easily than a level one.
kinematics::Pose looking_pose(double theta, double radius_m, double height_m,
                              double pitch_rad = 0.0) noexcept;

/// Step 3: the camera at distance d from the valve centre, looking straight at it, on the line
/// `frontal_weight` of the way from the line of sight from `seen_from` (where the camera first saw it) (0:
/// straight in from where the camera is, a short move Baxter can always make) to the wheel's normal (1: a
/// frontal view, no foreshortening, but often beyond Baxter's wrist for a valve turned away). The roll about
/// the view axis is left free (nearest to the camera's orientation now): the estimate does not depend on it.
/// The paper keeps the camera aligned with the base y-z plane here.
kinematics::Pose zoom_pose(const Eigen::Vector3d& valve_base, const Eigen::Vector3d& normal_base,
                           double distance_m, const Eigen::Vector3d& seen_from,
                           const Eigen::Matrix3d& current, double frontal_weight) noexcept;

/// The gripper orientation whose z axis points into the wheel (-n) and whose finger axis (y)
/// lies midway between two spokes, choosing among the spoke-symmetric solutions the one nearest
/// to `current` (so the last joint turns least). `led_spoke_offset_rad`: angle from an LED to the
/// nearest spoke, about n.
Eigen::Matrix3d gripper_rotation(const ValveEstimate& valve, int spoke_count, double led_spoke_offset_rad,
                                 const Eigen::Matrix3d& current) noexcept;

/// Step 5 in general form: the gripper endpoint on the wheel's normal line at `standoff_m` in
/// front of the wheel, pointing into it. With the camera aligned and centred this is the pose of
/// eqs. (4)-(6), for any camera pose it stays exact.
kinematics::Pose alignment_pose(const ValveEstimate& valve, double standoff_m,
                                const Eigen::Matrix3d& rotation) noexcept;

/// Step 6: the end of the straight line, `depth_m` past the wheel plane along -n.
kinematics::Pose insertion_pose(const ValveEstimate& valve, double depth_m,
                                const Eigen::Matrix3d& rotation) noexcept;

/// Eqs. (4)-(6) as the paper writes them, for the record and for tests: p0 the end-effector
/// position at the zoomed, centred pose, d the zoom distance, (d_y, d_z) the camera to
/// end-effector offsets, all in the base frame with the camera aligned.
struct PaperAlignment {
  double z_d = 0.0;                                    ///< eq. (4): d tan(alpha)
  double y_d = 0.0;                                    ///< eq. (4): d tan(beta)
  Eigen::Vector3d p_be = Eigen::Vector3d::Zero();      ///< eq. (5)
  Eigen::Matrix3d R_be = Eigen::Matrix3d::Identity();  ///< eq. (6)
};
PaperAlignment paper_alignment(const Eigen::Vector3d& p0, double alpha, double beta, double phi, double d,
                               double d_y, double d_z) noexcept;

/// Eq. (1)-(2): pitch alpha and yaw beta of a normal given in camera coordinates.
void normal_angles(const Eigen::Vector3d& eta_cam, double& alpha, double& beta) noexcept;

}  // namespace fsm
