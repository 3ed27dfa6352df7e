#include "fsm/posture_plan.hpp"

#include <algorithm>
#include <array>

#include "kinematics/inverse_kinematics.hpp"

namespace fsm {

PosturePlan plan_posture(const kinematics::Arm& arm, kinematics::ArmData& data,
                         const kinematics::ControllerParams& params, const kinematics::Pose& target,
                         const kinematics::Pose* line_end, kinematics::ToolFrame frame,
                         const kinematics::JointVector& q, double good_margin) noexcept {
  PosturePlan plan;
  std::array<kinematics::JointVector, kinematics::kIkMaxSeeds> seeds;
  kinematics::IkOptions opt;
  // The servo finishes the pose: the posture only has to be the right one, to a tenth of a mm.
  opt.position_tolerance_m = 1e-4;
  opt.orientation_tolerance_rad = 1e-3;
  const int n = kinematics::ik_seeds(arm, params, q, opt, seeds);
  int best_seed = -1;
  for (int i = 0; i < n; ++i) {
    const kinematics::IkResult a = kinematics::solve_ik(arm, data, params, target, frame, seeds[i], opt);
    if (!a.converged) continue;
    double margin = a.min_limit_margin;
    if (line_end != nullptr) {
      // The line is short and the servo follows it continuously: seeded from the posture.
      const kinematics::IkResult b = kinematics::solve_ik(arm, data, params, *line_end, frame, a.q, opt);
      if (!b.converged) continue;
      margin = std::min(margin, b.min_limit_margin);
    }
    if (margin > plan.margin) {
      plan.margin = margin;
      plan.q = a.q;
      best_seed = i;
    }
    if (plan.margin >= good_margin) break;
  }
  plan.found = best_seed >= 0;
  plan.joint_move = best_seed > 0;
  return plan;
}

}  // namespace fsm
