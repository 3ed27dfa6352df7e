#include "sim/trial.hpp"

#include <cmath>
#include <cstdio>

namespace sim {

TrialVerdict judge_trial(const World& world, int command, Side side, const Eigen::Vector3d& p_looking_base,
                         const TrialCriteria& criteria) {
  TrialVerdict v;
  const auto& sched = world.scene().schedule;
  if (command < 0 || command >= static_cast<int>(sched.size())) {
    v.reason = "no such command";
    return v;
  }
  const OperatorCommand& c = sched[command];
  const CommandStatus& s = world.commands()[command];
  v.expected_angle = signed_turn(c);
  if (!s.lit) {
    v.reason = "the valve never lit";
    return v;
  }
  const double end = s.ended_at_s >= 0.0 ? s.end_angle : world.valve(c.valve).angle;
  v.turned_angle = end - s.start_angle;
  v.turned = std::abs(v.turned_angle - v.expected_angle) <= world.scene().angle_tolerance;
  v.right_direction = v.turned_angle * v.expected_angle > 0.0;
  // Every contact in the window, whatever the arm was doing: the retract, the return and a park
  // after the wheel was turned count as much as the approach.
  int count = 0;
  for (const Collision& col : world.collisions()) {
    if (col.time_s <= criteria.window_start_s) continue;
    if (count++ == 0) v.first_collision_s = col.time_s;
  }
  // Records stop at the cap; the counter does not.
  if (world.collision_count() > static_cast<int>(world.collisions().size()) && count > 0)
    count += world.collision_count() - static_cast<int>(world.collisions().size());
  v.collisions = count;
  v.collision_after_turn = count > 0 && s.done && v.first_collision_s > s.ended_at_s;
  v.collision_free = count == 0;
  v.hand_distance =
      (world.true_pose(side, kinematics::ToolFrame::kHand).translation() - p_looking_base).norm();
  v.returned = v.hand_distance <= criteria.looking_tolerance &&
               world.true_arm_velocity(side).cwiseAbs().maxCoeff() < criteria.rest_speed;
  v.success = v.turned && v.right_direction && v.collision_free && v.returned;
  char buf[160];
  if (!v.right_direction) {
    std::snprintf(buf, sizeof buf, "turned %.1f deg, asked %.1f deg (wrong direction)",
                  v.turned_angle * 180 / M_PI, v.expected_angle * 180 / M_PI);
    v.reason = buf;
  } else if (!v.turned) {
    std::snprintf(buf, sizeof buf, "turned %.1f deg, asked %.1f deg", v.turned_angle * 180 / M_PI,
                  v.expected_angle * 180 / M_PI);
    v.reason = buf;
  } else if (!v.collision_free) {
    std::snprintf(buf, sizeof buf, "%d collision(s)", count);
    v.reason = buf;
  } else if (!v.returned) {
    std::snprintf(buf, sizeof buf, "hand %.3f m from the looking position or not at rest", v.hand_distance);
    v.reason = buf;
  }
  return v;
}

}  // namespace sim
