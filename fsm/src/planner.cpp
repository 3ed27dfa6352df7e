#include "fsm/planner.hpp"

#include <algorithm>
#include <cmath>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/inverse_kinematics.hpp"

namespace fsm {

using kinematics::JointVector;
using kinematics::Pose;

namespace {

// A joint-space path is checked against the other arm every tenth of a radian of its widest joint.
constexpr double kJointPathStepRad = 0.1;

}  // namespace

Planner::Planner(const kinematics::Arm& left, const kinematics::Arm& right, const CoreParams& params) noexcept
    : arms_{&left, &right}, params_(params) {}

bool Planner::legs_keep_clear(const kinematics::Arm& arm, const JointVector& q, const JointLegs& legs,
                              const kinematics::CentreLine& other) noexcept {
  JointVector from = q;
  for (int i = 0; i < legs.count; ++i) {
    if (!kinematics::joint_path_keeps_clear(arm, data_, from, legs.q[i], other, params_.arm_keep_out_m,
                                            kJointPathStepRad)) {
      return false;
    }
    from = legs.q[i];
  }
  return true;
}

PlanAnswer Planner::solve(const PlanRequest& rq) noexcept {
  PlanAnswer a;
  a.id = rq.id;
  a.kind = rq.kind;
  const kinematics::Arm& arm = *arms_[static_cast<int>(rq.side)];
  const auto& cp = params_.control;
  switch (rq.kind) {
    case PlanKind::kPosture: {
      const ArmRequest& m = rq.motion;
      const FrontOf wheel{m.wheel_point, m.wheel_normal, params_.wheel_keep_out_m};
      const bool keep_front = m.keep_in_front && params_.wheel_keep_out_m > 0.0 &&
                              m.wheel_normal.allFinite() && std::abs(m.wheel_normal.norm() - 1.0) < 1e-3;
      a.plan = plan_posture(arm, data_, cp, m.target, m.has_line_end ? &m.line_end : nullptr, m.frame, rq.q,
                            params_.plan_min_margin, m.turn_after_rad, params_.plan_backoff_m, m.joint_space,
                            &rq.other, params_.arm_keep_out_m, keep_front ? &wheel : nullptr);
      a.retreat = a.plan.found && a.plan.joint_move && params_.plan_retreat_m > 0.0;
      if (a.retreat) {
        a.retreat_pose = kinematics::forward(arm, data_, rq.q, kinematics::ToolFrame::kGripper);
        a.retreat_pose.translation() -= params_.plan_retreat_m * a.retreat_pose.linear().col(2);
        // Backing out closes on the other arm for one working across: the swing starts here.
        const kinematics::IkResult r =
            kinematics::solve_ik(arm, data_, cp, a.retreat_pose, kinematics::ToolFrame::kGripper, rq.q);
        a.retreat =
            !(r.converged && kinematics::closing_on(kinematics::centre_line_distance(
                                                        kinematics::centre_line(arm, data_, r.q), rq.other),
                                                    rq.apart_m, params_.arm_near_m));
      }
      break;
    }
    case PlanKind::kJointPath:
      // A joint-space move that would pass through the other arm is not made.
      a.clear = kinematics::joint_path_keeps_clear(arm, data_, rq.q, rq.motion.joint_target, rq.other,
                                                   params_.arm_keep_out_m, kJointPathStepRad);
      break;
    case PlanKind::kLegs:
      a.legs = joint_legs(rq.q, rq.goal, params_.swing);
      a.clear = legs_keep_clear(arm, rq.q, a.legs, rq.other);
      if (!a.clear && a.legs.count > 1) {  // the lifted swing passes the other arm: straight
        a.legs.q[0] = rq.goal;
        a.legs.count = 1;
        a.clear = legs_keep_clear(arm, rq.q, a.legs, rq.other);
      }
      break;
    case PlanKind::kReach: {
      const ReachQuery& q = rq.reach;
      a.reach.answered = true;
      a.reach.side = q.side;
      // Every grip until one has room (a posture at the limits is not one to rely on).
      for (int k = 0; k < std::max(1, q.rolls) && a.reach.margin < q.good_margin; ++k) {
        const Eigen::AngleAxisd roll(k * q.roll_step_rad, q.target.linear().col(2));
        Pose target = q.target, end = q.line_end;
        target.linear() = roll.toRotationMatrix() * q.target.linear();
        end.linear() = target.linear();
        const PosturePlan p = plan_posture(arm, data_, cp, target, &end, kinematics::ToolFrame::kGripper,
                                           rq.q, q.good_margin, q.turn_after_rad);
        if (p.found && p.margin > a.reach.margin) {
          a.reach.reachable = true;
          a.reach.margin = p.margin;
        }
      }
      break;
    }
  }
  return a;
}

bool InlinePlanner::post(const PlanRequest& request) noexcept {
  answers_[static_cast<int>(channel_of(request.kind))] = planner_.solve(request);
  return true;
}

bool InlinePlanner::take(PlanChannel channel, std::uint32_t id, PlanAnswer& out) noexcept {
  PlanAnswer& a = answers_[static_cast<int>(channel)];
  if (a.id != id || id == 0) return false;
  out = a;
  a.id = 0;
  return true;
}

}  // namespace fsm
