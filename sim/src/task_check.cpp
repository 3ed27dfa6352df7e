#include "sim/task_check.hpp"

#include <algorithm>
#include <cmath>

#include "arm_posture.hpp"
#include "kinematics/arm.hpp"
#include "kinematics/arm_data.hpp"
#include "kinematics/control_law.hpp"
#include "kinematics/head.hpp"

namespace sim {

namespace {

using detail::gripper_on_axis;

class Solver {
 public:
  Solver(const kinematics::ArmDescription& arm, double margin) : arm_(arm), margin_(margin) {
    // Faster gains than the paper's: this is a solver, not a motion.
    params_.kp = 10.0;
    params_.ko = 10.0;
    params_.joint_speed_limit = 4.0;
    params_.joint_limit_margin = margin;
  }

  // Moves q to the pose; false when it does not converge inside the limits less the margin.
  bool reach(kinematics::JointVector& q, const Eigen::Isometry3d& target, int iterations) {
    for (int it = 0; it < iterations; ++it) {
      const kinematics::ControlStep step = kinematics::control_step(arm_, data_, params_, q, target);
      if (step.position_error_m < 0.002 && step.orientation_error_rad < 0.01) return inside(q);
      q += step.qdot * params_.period_s;
    }
    return false;
  }

 private:
  bool inside(const kinematics::JointVector& q) const {
    // The solver's own limit handling stops at the margin; a hair's allowance for its last step.
    const double m = 0.5 * margin_;
    return ((q - arm_.lower()).array() >= m).all() && ((arm_.upper() - q).array() >= m).all();
  }

  kinematics::Arm arm_;
  kinematics::ArmData data_;
  kinematics::ControllerParams params_;
  double margin_;
};

}  // namespace

const char* to_string(TaskVerdict v) noexcept {
  switch (v) {
    case TaskVerdict::kOk:
      return "ok";
    case TaskVerdict::kUnreachable:
      return "unreachable";
    case TaskVerdict::kUnseen:
      return "unseen";
  }
  return "?";
}

bool task_reachable(const kinematics::RobotDescription& robot, kinematics::Side side, const Valve& valve,
                    const Eigen::Isometry3d& T_base_valve, kinematics::Direction direction,
                    const TaskCheckParams& p) {
  Solver solver(robot.arm(side), p.joint_margin_rad);
  const kinematics::JointVector neutral = detail::posture_for(robot.neutral, side);
  const double sense = direction == kinematics::Direction::kClockwise ? -1.0 : 1.0;
  const double sweep = p.turn_rad + p.turn_margin_rad;
  const int spokes = std::max(1, valve.spoke_count);
  const double turn_step = 0.26;  // rad between checked rolls of the turn
  // Every grip between two spokes (where eq. (3)'s roll phi puts the fingers), and the same grips
  // with the fingers the other way round (the gripper is symmetric).
  for (int k = 0; k < 2 * spokes; ++k) {
    const double roll = valve.spoke_angle0 + M_PI / spokes + M_PI * k / spokes;
    kinematics::JointVector q = neutral;
    if (!solver.reach(q, gripper_on_axis(T_base_valve, p.standoff_m, roll), 800)) continue;
    bool ok = solver.reach(q, gripper_on_axis(T_base_valve, -p.insertion_depth_m, roll), 400);
    const int steps = static_cast<int>(std::ceil(sweep / turn_step));
    for (int s = 1; ok && s <= steps; ++s) {
      const double a = roll + sense * sweep * s / steps;
      ok = solver.reach(q, gripper_on_axis(T_base_valve, -p.insertion_depth_m, a), 300);
    }
    // Out again at the turned roll.
    ok = ok && solver.reach(q, gripper_on_axis(T_base_valve, p.standoff_m, roll + sense * sweep), 400);
    if (ok) return true;
  }
  return false;
}

bool head_sees(const kinematics::RobotDescription& robot, const Valve& valve,
               const Eigen::Isometry3d& T_base_valve, const TaskCheckParams& p) {
  const kinematics::Head head(robot.head);
  const double lo = std::max(p.head_sweep_min_rad, head.lower());
  const double hi = std::min(p.head_sweep_max_rad, head.upper());
  const Eigen::Vector3d n = T_base_valve.linear().col(2);
  const Eigen::Vector3d c = T_base_valve.translation();
  const int pans = 53;
  for (int i = 0; i < pans; ++i) {
    const double pan = lo + (hi - lo) * i / (pans - 1);
    const Eigen::Isometry3d T_base_cam = head.camera_pose(pan);
    const Eigen::Vector3d to_cam = T_base_cam.translation() - c;
    if (n.dot(to_cam.normalized()) < std::cos(p.max_view_angle_rad)) continue;
    const Eigen::Isometry3d T_cam_valve = T_base_cam.inverse() * T_base_valve;
    std::array<Eigen::Vector2d, 4> px;
    bool in = true;
    for (int k = 0; in && k < 4; ++k) {
      in = p.head_camera.project(T_cam_valve * valve.leds[k], px[k]) && px[k].x() >= p.image_margin_px &&
           px[k].y() >= p.image_margin_px && px[k].x() < p.head_camera.width - p.image_margin_px &&
           px[k].y() < p.head_camera.height - p.image_margin_px;
    }
    if (!in) continue;
    double closest = 1e9;
    for (int k = 0; k < 4; ++k) closest = std::min(closest, (px[k] - px[(k + 1) % 4]).norm());
    if (closest >= p.min_led_spacing_px) return true;
  }
  return false;
}

TaskVerdict check_task(const kinematics::RobotDescription& robot, const Valve& valve,
                       const Eigen::Isometry3d& T_base_valve, kinematics::Direction direction,
                       const TaskCheckParams& params) {
  if (!head_sees(robot, valve, T_base_valve, params)) return TaskVerdict::kUnseen;
  for (const kinematics::Side side : {kinematics::Side::kLeft, kinematics::Side::kRight}) {
    if (task_reachable(robot, side, valve, T_base_valve, direction, params)) return TaskVerdict::kOk;
  }
  return TaskVerdict::kUnreachable;
}

}  // namespace sim
