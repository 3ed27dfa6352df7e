#pragma once
/// fsm::plan_posture: a joint posture for a pose the arm must hold before a straight line (step 5
/// before step 6a). The DLS servo of eqs. (11)-(15) is local: from some postures it runs w0 or s0
/// into a limit although the pose is reachable on the other wrist branch or with the elbow
/// swung. Inverse kinematics from several seeds (kinematics::ik_seeds) finds the posture; the
/// servo's own way (the first seed, the current posture) is kept whenever it has room.
/// RT-safe: no allocation, bounded work (at most 2 * kIkMaxSeeds IK runs).

#include <cstdint>

#include "kinematics/arm.hpp"
#include "kinematics/arm_clearance.hpp"
#include "kinematics/arm_data.hpp"
#include "kinematics/controller_params.hpp"

namespace fsm {

/// A plane a joint-space move keeps the hand (w1 -> gripper endpoint) `keep_out_m` in front of.
struct FrontOf {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = -Eigen::Vector3d::UnitX();  ///< unit, towards the side kept to
  double keep_out_m = 0.0;
};

struct PosturePlan {
  bool found = false;       ///< some posture reaches the target (and the line's end)
  bool joint_move = false;  ///< it is not the servo's own: go there in joint space first
  kinematics::JointVector q = kinematics::JointVector::Zero();
  double margin = -1.0;  ///< its normalized joint-limit margin, the worse of both ends
  int seed = -1;         ///< the kinematics::ik_seeds index it came from (0: the current posture)
  kinematics::JointVector q_backoff = kinematics::JointVector::Zero();  ///< with backoff_m
  bool has_backoff = false;
  /// Why the seeds' postures were refused (what a failed plan reports): IK did not converge on the
  /// target, or on the line's end; the turn would end at the last joint's stop; the joint-space way
  /// there closes on the other arm, or passes behind the wheel's plane.
  struct Refusals {
    std::uint8_t no_ik = 0, no_line = 0, turn_stop = 0, other_arm = 0, wheel_plane = 0;
  } refused;
};

/// `line_end` (may be null): the pose the straight line from `target` ends at; the posture must
/// reach it too, inside the limits, and from there the last joint must still turn the tool by
/// `turn_after_rad` about its z (cw > 0). A posture whose margin is at least `good_margin` (0 at a
/// limit, 1 at mid-range) ends the search; otherwise the roomiest is returned. `backoff_m` > 0:
/// also the posture `backoff_m` behind the target along its z (same branch), where a joint-space
/// move should end, so that it swings the hand far from what the target is close to.
/// `joint_space`: the servo's own way is not to be trusted (it stalled on the way there): any
/// posture found, the current posture's own included, is gone to in joint space.
/// `keep_clear` (may be null): the other arm's centre line; a posture gone to in joint space must
/// keep this arm's centre line `clearance_m` from it all along the way (a wrist flipped on the
/// way swung the hand through the other arm, and the robot's own body). `front_of` (may be null):
/// such a move also keeps the hand in front of that plane all along (kinematics/plane_clearance.hpp),
/// to its back-off posture when it has one.
PosturePlan plan_posture(const kinematics::Arm& arm, kinematics::ArmData& data,
                         const kinematics::ControllerParams& params, const kinematics::Pose& target,
                         const kinematics::Pose* line_end, kinematics::ToolFrame frame,
                         const kinematics::JointVector& q, double good_margin, double turn_after_rad = 0.0,
                         double backoff_m = 0.0, bool joint_space = false,
                         const kinematics::CentreLine* keep_clear = nullptr, double clearance_m = 0.0,
                         const FrontOf* front_of = nullptr) noexcept;

}  // namespace fsm
