// Step 6a-c: straight into the wheel, the turn of the last joint, back out along the same line,
// and from the standoff a look at how far the wheel went.
#include <algorithm>
#include <cmath>

#include "steps/step_context.hpp"

namespace fsm::detail {

StepOutcome step_approach(StepContext& c) noexcept {
  StepState& s = c.s;
  AlignState& a = s.align;
  JobContext& job = c.job;
  const MachineParams& p = c.p;
  const HandView& hand = c.hand;
  if (c.new_hand && valve_in_view(hand)) {
    // Visual servo on the line (step 6a): the centre seen now, relative to the camera that moves
    // with the gripper, corrects the end sideways; the depth stays the step-5 one.
    const Eigen::Vector3d n = job.estimate.n_base.normalized();
    Eigen::Vector3d lateral = hand.p_base - job.estimate.p_base;
    lateral -= lateral.dot(n) * n;
    a.approach_shift += p.approach_servo_gain * (lateral - a.approach_shift);
    const double norm = a.approach_shift.norm();
    if (norm > p.approach_servo_max_m) a.approach_shift *= p.approach_servo_max_m / norm;
  }
  Pose end = a.inserted;
  end.translation() += a.approach_shift;
  request(c, ArmMode::kLine, ToolFrame::kGripper, end, p.approach_speed_m_s, 0.0, false);
  // Close up the LEDs may leave the view or blur: "switched off" is judged before the line only.
  if (motion_unreachable(c)) {
    if (a.grips_tried + 1 < p.spoke_count) {
      // The line ran into a limit: back out along it and align with the next grip, which asks
      // another posture of the arm.
      job.retract_for = RetractFor::kNextGrip;
      request(c, ArmMode::kLine, ToolFrame::kGripper, a.pre_approach, p.approach_speed_m_s, 0.0, true);
      return go_to(State::kRetract, Reason::kLineBlocked);
    }
    if (!job.tried_other_arm) {
      // Every grip of this arm ran its line into a limit (an arm that passed step 3's reach check
      // with little room): back out along the line, then the other arm.
      job.retract_for = RetractFor::kOtherArm;
      request(c, ArmMode::kLine, ToolFrame::kGripper, a.pre_approach, p.approach_speed_m_s, 0.0, true);
      return go_to(State::kRetract, Reason::kLastGripBlocked);
    }
    return abort_job(c, Reason::kNoArmCanInsert, true);
  }
  if (!motion_reached(c)) return stay();
  TurnState& t = s.turn;
  t.tracking = false;
  t.wheel_turned = 0.0;
  t.extra_rad = 0.0;
  // Clockwise as seen from the robot facing the wheel is a positive turn about the gripper axis,
  // which points into the wheel.
  const double sign = job.job.direction == kinematics::Direction::kClockwise ? 1.0 : -1.0;
  a.inserted = end;  // where the fingers are: the turn and the retreat start from here
  request(c, ArmMode::kTurn, ToolFrame::kGripper, a.inserted, p.turn_speed_rad_s,
          sign * (job.turn_goal_rad + job.turn_play_now_rad), true);
  return go_to(State::kTurn, Reason::kInserted);
}

StepOutcome step_turn(StepContext& c) noexcept {
  StepState& s = c.s;
  TurnState& t = s.turn;
  JobContext& job = c.job;
  const MachineParams& p = c.p;
  const Inputs& in = c.in;
  // The LEDs turn with the wheel and the camera with the gripper: the LED pattern's angle about
  // the wheel axis, in the base frame, is the wheel's own angle. Watch it, stop when the wheel
  // (not the gripper) has turned as asked, and turn on a little if the fingers slipped.
  const double sign = job.job.direction == kinematics::Direction::kClockwise ? -1.0 : 1.0;  // about n
  if (c.new_hand && valve_in_view(c.hand)) {
    const double angle = wheel_angle(c, c.hand.led_base);
    if (t.tracking) t.wheel_turned += std::remainder(angle - t.last_angle, kLedPeriodRad);
    t.tracking = true;
    t.last_angle = angle;
    t.last_seen_t = in.t;
  }
  const bool watching = t.tracking && in.t - t.last_seen_t < 0.3;
  const double turned = sign * t.wheel_turned;
  // Stopping early on what the LEDs say would trust one noisy view of a wheel half hidden by the
  // fingers; turning on after the planned turn, when they say it fell short, does not.
  const bool done = watching && turned >= job.turn_goal_rad + p.turn_tolerance_rad;
  if (!done && motion_reached(c)) {
    const double remaining = job.turn_goal_rad - turned;
    if (watching && remaining > p.turn_tolerance_rad && t.extra_rad + remaining <= p.max_turn_extra_rad) {
      t.extra_rad += remaining;
      request(c, ArmMode::kTurn, ToolFrame::kGripper, s.align.inserted, p.turn_speed_rad_s, -sign * remaining,
              true);
      return stay();
    }
  }
  if (!done && !motion_reached(c)) return stay();
  job.turned = true;
  request(c, ArmMode::kLine, ToolFrame::kGripper, s.align.pre_approach, p.approach_speed_m_s, 0.0, true);
  return go_to(State::kRetract, Reason::kTurned);
}

std::optional<StepOutcome> verify_turn(StepContext& c) noexcept {
  // Most turns are not watched (the fingers hide the LEDs) and the fingers' free play before they
  // push spreads the wheel's turn by +-10 deg: from the standoff the camera sees the whole wheel
  // again. Its LEDs against those seen from there before the line (one of four alike: the error
  // taken within a quarter turn) say how far it went.
  StepState& s = c.s;
  VerifyState& v = s.verify;
  JobContext& job = c.job;
  const MachineParams& p = c.p;
  const Inputs& in = c.in;
  if (!job.turned || job.turn_made_up || p.turn_verify_short_rad <= 0.0) return std::nullopt;
  if (!job.verifying) {
    job.verifying = true;
    v.t0 = in.t;
    v.count = 0;
    v.sum = 0.0;
  }
  const double sign = job.job.direction == kinematics::Direction::kClockwise ? -1.0 : 1.0;  // about n
  // Only this wheel counts: turned far enough for the operator it goes dark, and the next one may
  // light in the same view.
  if (c.new_hand && same_wheel(c, c.hand)) {
    v.sum += std::remainder(wheel_angle(c, c.hand.led_base) - s.turn.ref_angle - sign * job.turn_goal_rad,
                            kLedPeriodRad);
    ++v.count;
  }
  if (v.count < std::max(1, p.refine_samples)) {
    if (in.t - v.t0 <= p.switched_off_s) return stay();
    job.verifying = false;  // no view of it: back as planned
    return std::nullopt;
  }
  job.verifying = false;
  const double short_by = -sign * v.sum / v.count;
  if (short_by <= p.turn_verify_short_rad) return std::nullopt;
  // In again for the rest: a fresh estimate from here (the spokes have moved), a grip between
  // them, the line and a turn of what is missing, plus the play this wheel showed (the fingers
  // start mid-gap again), at most twice the configured.
  job.turn_made_up = true;
  job.turn_play_now_rad =
      std::min(job.turn_play_now_rad + s.turn.extra_rad + short_by, 2.0 * p.turn_play_rad);
  job.turn_goal_rad = short_by;
  s.filter.clear();
  v.same_wheel_t = in.t;
  hold(s);
  return go_to(State::kPoseEstimation, Reason::kTurnShort);
}

StepOutcome step_retract(StepContext& c) noexcept {
  StepState& s = c.s;
  JobContext& job = c.job;
  const MachineParams& p = c.p;
  request(c, ArmMode::kLine, ToolFrame::kGripper, s.align.pre_approach, p.approach_speed_m_s, 0.0, false);
  const bool reached = motion_reached(c);
  const bool unreachable = motion_unreachable(c);
  if (!reached && !unreachable) return stay();
  switch (job.retract_for) {
    case RetractFor::kOtherArm:
      job.retract_for = RetractFor::kReturn;
      if (unreachable) return abort_job(c, Reason::kRetractBlocked, true);  // stuck in the wheel
      job.inside_wheel = false;
      return try_other_arm(c, Reason::kLastGripBlocked);
    case RetractFor::kNextGrip:
      job.retract_for = RetractFor::kReturn;
      if (!reached) return abort_job(c, Reason::kRetractBlocked, false);  // nothing turned: it fails
      job.inside_wheel = false;
      (void)next_grip(c);  // the line's grip was not the last (step_approach)
      request_alignment(c, true);
      return go_to(State::kAlignment, Reason::kNextGrip);
    case RetractFor::kReturn:
      break;
  }
  job.inside_wheel = false;
  if (reached) {
    if (const std::optional<StepOutcome> v = verify_turn(c)) return *v;
  }
  (void)request_return(c, true);  // its start: the pose part is not under way yet
  return go_to(State::kReturn, Reason::kRetracted);
}

}  // namespace fsm::detail
