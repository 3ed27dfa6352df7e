#include "fsm/posture_plan.hpp"

#include <algorithm>
#include <array>

#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/joint_turn.hpp"
#include "kinematics/plane_clearance.hpp"

namespace fsm {

namespace {
// The path check's sampling: a tenth of a radian of the joint moving most, which moves the hand
// at most about 3 cm (the wrist's 0.3 m to the fingertips).
constexpr double kPathStepRad = 0.1;
// A posture 10 cm behind the target on the same branch moves no joint by more than this; IK that
// jumps further went to another branch (seen: shoulder 1 rad away), and the servo in from there
// would hold the target in that other posture, with none of the plan's room.
constexpr double kBackoffBranchRad = 0.5;
}  // namespace

PosturePlan plan_posture(const kinematics::Arm& arm, kinematics::ArmData& data,
                         const kinematics::ControllerParams& params, const kinematics::Pose& target,
                         const kinematics::Pose* line_end, kinematics::ToolFrame frame,
                         const kinematics::JointVector& q, double good_margin, double turn_after_rad,
                         double backoff_m, bool joint_space, const kinematics::CentreLine* keep_clear,
                         double clearance_m, const FrontOf* front_of) noexcept {
  PosturePlan plan;
  constexpr int kLast = kinematics::kArmJoints - 1;
  const double axis_sign = kinematics::last_joint_sense(arm, frame);
  const double lo = arm.lower()[kLast] + params.joint_limit_margin;
  const double hi = arm.upper()[kLast] - params.joint_limit_margin;
  std::array<kinematics::JointVector, kinematics::kIkMaxSeeds> seeds;
  kinematics::IkOptions opt;
  // The servo finishes the pose: the posture only has to be the right one, to a tenth of a mm.
  opt.position_tolerance_m = 1e-4;
  opt.orientation_tolerance_rad = 1e-3;
  const int n = kinematics::ik_seeds(arm, params, q, opt, seeds);
  int best_seed = -1;
  for (int i = 0; i < n; ++i) {
    const kinematics::IkResult a = kinematics::solve_ik(arm, data, params, target, frame, seeds[i], opt);
    if (!a.converged) {
      ++plan.refused.no_ik;
      continue;
    }
    double margin = a.min_limit_margin;
    if (line_end != nullptr) {
      // The line is short and the servo follows it continuously: seeded from the posture.
      const kinematics::IkResult b = kinematics::solve_ik(arm, data, params, *line_end, frame, a.q, opt);
      if (!b.converged) {
        ++plan.refused.no_line;
        continue;
      }
      margin = std::min(margin, b.min_limit_margin);
      const double q_end = b.q[kLast] + axis_sign * turn_after_rad;
      if (q_end < lo || q_end > hi) {  // the turn would end at the joint's stop
        ++plan.refused.turn_stop;
        continue;
      }
    }
    // Gone to in joint space (every seed but the servo's own, or all of them when told): the way
    // there must pass clear of the other arm.
    const bool by_joints = i > 0 || joint_space;
    if (by_joints && keep_clear != nullptr &&
        !kinematics::joint_path_keeps_clear(arm, data, q, a.q, *keep_clear, clearance_m, kPathStepRad)) {
      ++plan.refused.other_arm;
      continue;
    }
    if (by_joints && front_of != nullptr &&
        !kinematics::joint_path_keeps_in_front(arm, data, q, a.q, front_of->point, front_of->normal,
                                               front_of->keep_out_m, kPathStepRad)) {
      ++plan.refused.wheel_plane;
      continue;
    }
    if (margin > plan.margin) {
      plan.margin = margin;
      plan.q = a.q;
      best_seed = i;
    }
    if (plan.margin >= good_margin) break;
  }
  plan.found = best_seed >= 0;
  plan.seed = best_seed;
  // IK from the current posture converging says nothing of the servo's path there: the LM steps
  // jump where the servo may bounce off a singularity into a shoulder or elbow limit.
  plan.joint_move = best_seed > 0 || (plan.found && joint_space);
  if (plan.joint_move && backoff_m > 0.0) {
    kinematics::Pose back = target;
    back.translation() -= backoff_m * target.linear().col(2);
    const kinematics::IkResult c = kinematics::solve_ik(arm, data, params, back, frame, plan.q, opt);
    // Behind the target is nearer the other arm for one working across: then to the target itself.
    plan.has_backoff =
        c.converged && (c.q - plan.q).cwiseAbs().maxCoeff() <= kBackoffBranchRad &&
        (keep_clear == nullptr ||
         kinematics::joint_path_keeps_clear(arm, data, q, c.q, *keep_clear, clearance_m, kPathStepRad));
    plan.q_backoff = c.q;
  }
  return plan;
}

}  // namespace fsm
