#include "steps/step_context.hpp"

#include <Eigen/Geometry>

namespace fsm::detail {

void request(StepContext& c, ArmMode mode, ToolFrame frame, const Pose& target, double speed, double turn_rad,
             bool new_motion) noexcept {
  StepState& s = c.s;
  ArmRequest& arm = s.arm;
  if (new_motion || arm.mode != mode || arm.frame != frame || arm.side != s.side) {
    arm.id = s.next_request_id++;
    s.reached_t = -1.0;
    // A turn is the last joint's alone, one way: how far it went is how far that joint moved.
    s.turn_from_q7 = c.in.arms[idx(s.side)].q[kinematics::kArmJoints - 1];
  }
  arm.side = s.side;
  arm.mode = mode;
  arm.frame = frame;
  arm.target = target;
  arm.speed = speed;
  arm.turn_rad = turn_rad;
  // Planned only where the servo's own way is known not to do or may not (request_alignment,
  // request_looking, a stalled zoom, the return): a joint-space move from afar can swing the hand
  // through a panel, one from the zoom pose stays short.
  arm.plan = false;
  arm.joint_space = false;
  arm.has_line_end = false;
  arm.stall_s = 0.0;
  // The wheel this job works at, once known: its estimate, or what the zoom has of it.
  arm.keep_in_front = c.job.estimate.valid || (c.state == State::kZoom && s.zoom.valid);
  arm.wheel_point = c.job.estimate.valid ? c.job.estimate.p_base : s.zoom.valve;
  arm.wheel_normal = c.job.estimate.valid ? c.job.estimate.n_base : s.zoom.normal;
  const bool fine = frame == ToolFrame::kGripper;  // alignment, lines: the gripper frame
  arm.position_tolerance_m = fine ? c.p.fine_position_tolerance_m : c.p.coarse_position_tolerance_m;
  arm.orientation_tolerance_rad =
      fine ? c.p.fine_orientation_tolerance_rad : c.p.coarse_orientation_tolerance_rad;
}

void hold(StepState& s) noexcept {
  if (s.arm.mode != ArmMode::kHold) {
    s.arm.id = s.next_request_id++;
    s.arm.mode = ArmMode::kHold;
  }
}

bool motion_reached(const StepContext& c) noexcept {
  return c.in.motion.request_id == c.s.arm.id && c.in.motion.reached;
}

bool motion_unreachable(const StepContext& c) noexcept {
  return c.in.motion.request_id == c.s.arm.id && c.in.motion.unreachable;
}

void begin_arm_search(StepState& s) noexcept {
  s.search.shift = 0;
  s.search.plan_looking = false;
  s.search.retreat = Retreat::kUndecided;
}

void request_alignment(StepContext& c, bool new_motion) noexcept {
  AlignState& a = c.s.align;
  request(c, ArmMode::kPose, ToolFrame::kGripper, a.pre_approach, 0.0, 0.0, new_motion);
  c.s.arm.plan = true;
  c.s.arm.has_line_end = true;
  c.s.arm.line_end = a.inserted;
  c.s.arm.turn_after_rad = whole_turn_rad(c);
}

bool next_grip(StepContext& c) noexcept {
  AlignState& a = c.s.align;
  if (++a.grips_tried >= c.p.spoke_count) return false;
  const double step = 2.0 * M_PI / c.p.spoke_count;
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(step, a.pre_approach.linear().col(2)).toRotationMatrix() * a.pre_approach.linear();
  a.pre_approach.linear() = r;
  a.inserted.linear() = r;
  return true;
}

Pose zoom_target(const StepContext& c) noexcept {
  const ZoomState& z = c.s.zoom;
  const double distance = c.p.zoom_distance_m + (z.via_done ? 0.0 : c.p.zoom_via_m);
  return zoom_pose(z.valve, z.normal, distance, z.seen_from, c.in.arms[idx(c.s.side)].camera.linear(),
                   c.p.zoom_frontal_weight);
}

double whole_turn_rad(const StepContext& c) noexcept {
  // The asked angle, the play, and what a slip may add (step 6b); cw is positive about the tool.
  return (c.job.job.direction == kinematics::Direction::kClockwise ? 1.0 : -1.0) *
         (c.job.turn_goal_rad + c.job.turn_play_now_rad + c.p.max_turn_extra_rad);
}

WristRoom wrist_room(const StepContext& c, const ArmState& arm, Side side) noexcept {
  WristRoom room;
  room.q_now = arm.q[6];
  room.lower = c.p.wrist_lower_rad[idx(side)];
  room.upper = c.p.wrist_upper_rad[idx(side)];
  room.axis_sign = c.p.wrist_axis_sign[idx(side)];
  room.turn_rad = whole_turn_rad(c);
  return room;
}

bool same_wheel(const StepContext& c, const HandView& hand) noexcept {
  return valve_in_view(hand) && (hand.p_base - c.job.estimate.p_base).norm() < kSameWheelM;
}

double wheel_angle(const StepContext& c, const Eigen::Vector3d& led_base) noexcept {
  const Eigen::Vector3d n = c.job.estimate.n_base.normalized();
  const Eigen::Vector3d ref = n.unitOrthogonal();
  return std::atan2(led_base.dot(n.cross(ref)), led_base.dot(ref));
}

void ask_reach(StepContext& c, Side side) noexcept {
  // Step 5's poses as they would be from the estimate so far, for `side`'s arm.
  const MachineParams& p = c.p;
  ValveEstimate e;
  e.valid = true;
  e.p_base = c.s.zoom.valve;
  e.n_base = c.s.zoom.normal;
  e.led_base = c.s.zoom.led;
  const ArmState& a = c.in.arms[idx(side)];
  const WristRoom room = wrist_room(c, a, side);
  const Grip g = gripper_rotation(e, p.spoke_count, p.led_spoke_offset_rad, a.gripper.linear(), room);
  ReachQuery& q = c.out.reach;
  q.ask = true;
  q.side = side;
  q.target = alignment_pose(e, p.approach_standoff_m, g.rotation);
  q.line_end = insertion_pose(e, p.insertion_depth_m - p.approach_margin_m, g.rotation);
  q.turn_after_rad = room.turn_rad;
  q.rolls = p.spoke_count;
  q.roll_step_rad = 2.0 * M_PI / p.spoke_count;
  q.good_margin = p.reach_good_margin;
}

void request_looking(StepContext& c, bool new_motion) noexcept {
  request(c, ArmMode::kPose, ToolFrame::kCamera, shifted_looking_pose(c), 0.0, 0.0, new_motion);
  // The looks from beside it are short moves from a posture that reached the looking pose.
  c.s.arm.plan = c.s.search.plan_looking && c.s.search.shift == 0;
  c.s.arm.joint_space = c.s.arm.plan;
}

Pose shifted_looking_pose(const StepContext& c) noexcept {
  const StepState& s = c.s;
  if (s.search.shift == 0) return s.looking;
  // Beside (horizontally, across the bearing) and above or below the looking position.
  const Eigen::Vector3d across(-std::sin(s.theta), std::cos(s.theta), 0.0);
  const double d = c.p.search_shift_m;
  const Eigen::Vector3d offsets[kSearchShifts] = {
      d * across, -d * across, 0.75 * d * Eigen::Vector3d::UnitZ(), -0.75 * d * Eigen::Vector3d::UnitZ()};
  Pose pose = s.looking;
  pose.translation() += offsets[s.search.shift - 1];
  return pose;
}

StepOutcome abort_job(StepContext& c, Reason why, bool leave_along_line, Reason transition) noexcept {
  c.s.abort.reason = why;
  c.s.abort.phase = leave_along_line ? AbortPhase::kAlongLine : AbortPhase::kReturn;
  return go_to(State::kAborting, transition == Reason::kNone ? why : transition);
}

}  // namespace fsm::detail
