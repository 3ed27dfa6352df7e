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

/// Step 2 when the head camera measured where the valve is: the camera `distance_m` from the
/// valve on the view axis of the paper's looking pose at bearing theta (pitched down by
/// `pitch_rad`), never farther out from the base z axis than `max_radius_m`, its height within
/// [height_lo_m, height_hi_m] (Baxter's comfortable band) and the pitch turned to keep the wheel
/// on the view axis where the height was clamped. The paper's fixed p_l is placed for panels at its 0.9 m; a
/// panel at 0.7 m would have the fingers at its wheels, one higher or lower out of view.
kinematics::Pose looking_pose_towards(double theta, const Eigen::Vector3d& valve_base, double distance_m,
                                      double max_radius_m, double height_lo_m, double height_hi_m,
                                      double pitch_rad) noexcept;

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

/// Room the last joint needs for the turn that follows the alignment (step 6b).
struct WristRoom {
  double q_now = 0.0;     ///< last joint now [rad]
  double lower = -3.059;  ///< its limits, less any margin [rad]
  double upper = 3.059;
  double axis_sign = 1.0;   ///< +1 when a positive joint turn is a positive roll about the tool's z
  double turn_rad = 0.0;    ///< the roll about the tool's z the turn will make (cw > 0) [rad]
  double min_margin = 0.3;  ///< candidates closer than this to a limit are avoided [rad]
};

/// A grip chosen with room for the turn.
struct Grip {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double roll_rad = 0.0;  ///< roll about the tool's z from the current orientation to it (may exceed pi)
  bool has_room = false;  ///< false: no candidate fits the turn; this one has the most room
};

/// A roll beyond this is not left to the pose servo: a half-turn's quaternion error could send
/// the wrist either way round, and the prediction of the last joint would not hold.
inline constexpr double kLargestServoRoll = 0.75 * 3.14159265358979;

/// As above, but among the symmetric solutions only those from which the last joint can make the
/// whole turn without reaching a limit (Baxter's w2 spans 350 degrees: a gripper aligned near one
/// end cannot turn far towards it). The joint's angle at each candidate is predicted from the
/// roll between `current` and the candidate, either way round; rolls beyond kLargestServoRoll are
/// the last resort (the caller turns the wrist first, see Grip::roll_rad). When none has room,
/// the one with the most.
Grip gripper_rotation(const ValveEstimate& valve, int spoke_count, double led_spoke_offset_rad,
                      const Eigen::Matrix3d& current, const WristRoom& room) noexcept;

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
