// Steps 4 and 5: the estimates of the zoom pose filtered into one, then the gripper aligned on
// the wheel's axis at the standoff, where the camera measures the wheel once more.
#include <cmath>

#include <Eigen/Geometry>

#include "steps/step_context.hpp"

namespace fsm::detail {

namespace {

/// Step 5 begins from the estimate: the grip, the standoff and the line's end.
void begin_alignment(StepContext& c) noexcept {
  StepState& s = c.s;
  JobContext& job = c.job;
  const MachineParams& p = c.p;
  const ArmState& arm = c.in.arms[idx(s.side)];
  const Grip grip = gripper_rotation(job.estimate, p.spoke_count, p.led_spoke_offset_rad,
                                     arm.gripper.linear(), wrist_room(c, arm, s.side));
  AlignState& a = s.align;
  a = AlignState{};
  a.pre_approach = alignment_pose(job.estimate, p.approach_standoff_m, grip.rotation);
  // d_t of sec. 6 less the security value.
  a.inserted = insertion_pose(job.estimate, p.insertion_depth_m - p.approach_margin_m, grip.rotation);
  if (!job.turn_made_up) {  // a make-up turn starts at the standoff: the way back is the first one's
    job.q_back = arm.q;
    job.back_pose = arm.gripper;
    job.has_q_back = true;
  }
  a.refine_left = p.refine_samples;
  // A half turn of the wrist is made by the last joint alone, the way round that leaves room for
  // the turn; the pose servo then has only a small roll left.
  a.wrist_first = std::abs(grip.roll_rad) > kLargestServoRoll;
  a.wrist_roll = grip.roll_rad;
  if (a.wrist_first) {
    request(c, ArmMode::kTurn, ToolFrame::kGripper, a.pre_approach, p.turn_speed_rad_s, a.wrist_roll, true);
  } else {
    request_alignment(c, true);
  }
}

/// At the standoff the camera is three times closer than at step 4 and the arm almost where the
/// line needs it: the centre re-measured here cancels the arm's model error between the two
/// postures (the camera moves with the gripper). The normal too, the rim's ellipse being larger
/// and less foreshortened here, unless it is the planar ambiguity's other branch. And the LEDs'
/// angle, the one step 6c compares with from this same place after the turn: step 4's roll, seen
/// from afar and aslant, can be 15-20 deg off.
void refine_at_standoff(StepContext& c) noexcept {
  AlignState& a = c.s.align;
  ValveEstimate& estimate = c.job.estimate;
  const HandView& hand = c.hand;
  if (c.new_hand && valve_in_view(hand)) {
    a.refine_sum += hand.p_base;
    ++a.refine_count;
    --a.refine_left;
    a.refine_led_sum +=
        std::remainder(wheel_angle(c, hand.led_base) - wheel_angle(c, estimate.led_base), kLedPeriodRad);
    ++a.refine_led_count;
    const Eigen::Vector3d n = hand.n_base.normalized();
    if (n.dot(estimate.n_base.normalized()) >= std::cos(kRefineNormalGate)) {
      a.refine_normal_sum += n;
      ++a.refine_normal_count;
    }
  }
  if (a.refine_left == 0 && a.refine_count > 0) {
    estimate.p_base = a.refine_sum / a.refine_count;
    Eigen::Matrix3d r = a.pre_approach.linear();
    if (2 * a.refine_normal_count > a.refine_count) {
      // Tilt the grip with the normal (the smallest rotation): the fingers keep their place
      // between the spokes.
      const Eigen::Vector3d n_new = a.refine_normal_sum.normalized();
      r = Eigen::Quaterniond::FromTwoVectors(estimate.n_base.normalized(), n_new).toRotationMatrix() * r;
      estimate.n_base = n_new;
    }
    a.pre_approach = alignment_pose(estimate, c.p.approach_standoff_m, r);
    a.inserted = insertion_pose(estimate, c.p.insertion_depth_m - c.p.approach_margin_m, r);
    request_alignment(c, true);
  }
}

}  // namespace

StepOutcome step_pose_estimation(StepContext& c) noexcept {
  StepState& s = c.s;
  JobContext& job = c.job;
  const MachineParams& p = c.p;
  const Inputs& in = c.in;
  hold(s);
  if (job.turn_made_up) {
    // Step 6c's fresh estimate, of this wheel only. Gone dark, the operator took its turn as
    // done (another may have lit): back as after any turn.
    if (c.new_hand && same_wheel(c, c.hand)) {
      s.verify.same_wheel_t = in.t;
      s.filter.add(c.hand);
    }
    if (in.t - s.verify.same_wheel_t > p.switched_off_s) {
      (void)request_return(c, true);  // its start: the pose part is not under way yet
      return go_to(State::kReturn, Reason::kValveSwitchedOff);
    }
  } else if (c.new_hand && valve_in_view(c.hand)) {
    s.filter.add(c.hand);
  }
  if (in.t - s.last_leds_t > p.occlusion_timeout_s)
    return go_to(State::kHeadSearch, Reason::kLedsLostInEstimation);
  if (s.filter.size() < p.samples_per_estimate && s.filter.size() < SampleFilter::kCapacity) return stay();
  const ValveEstimate e =
      s.filter.result(p.filter_gate_rad, p.filter_sigmas, (p.samples_per_estimate + 1) / 2, p.spoke_count);
  s.filter.clear();
  if (!e.valid) return go_to(State::kZoom, Reason::kEstimateRejected);
  job.estimate = e;
  begin_alignment(c);
  return go_to(State::kAlignment, Reason::kEstimateReady);
}

StepOutcome step_alignment(StepContext& c) noexcept {
  StepState& s = c.s;
  AlignState& a = s.align;
  JobContext& job = c.job;
  const MachineParams& p = c.p;
  const Inputs& in = c.in;
  const HandView& hand = c.hand;
  // Judged at the standoff, where the camera faces the wheel (a planned joint-space move on the
  // way may turn it away).
  if (motion_reached(c) && hand.fresh && hand.lit_sets == 0 && in.t - s.last_leds_t > p.switched_off_s)
    return abort_job(c, Reason::kValveSwitchedOff, false);
  if (a.wrist_first) {
    request(c, ArmMode::kTurn, ToolFrame::kGripper, a.pre_approach, p.turn_speed_rad_s, a.wrist_roll, false);
    if (!motion_reached(c)) return stay();
    a.wrist_first = false;
    request_alignment(c, true);
    return stay();
  }
  request_alignment(c, false);
  if (in.motion.request_id == s.arm.id && in.motion.joint_started && job.has_q_back && !job.turn_made_up) {
    // The way back retraces the joint-space part from its end to where it began (after the
    // retreat), not a straight joint path to the zoom posture, which can sweep a neighbour.
    job.q_back = in.motion.joint_from;
  }
  if (motion_unreachable(c)) {
    // The wheel's symmetry offers other grips (the fingers a spoke gap further round): each
    // asks another posture, and another room for the turn, of the arm.
    if (next_grip(c)) {
      request_alignment(c, true);
      return stay();
    }
    return try_other_arm(c, Reason::kNoGripReachable);
  }
  if (!motion_reached(c)) return stay();
  if (a.refine_left > 0) {
    refine_at_standoff(c);
    return stay();
  }
  if (!a.room_checked) {
    // The plan judged the turn's room on its IK posture; the servo, free in the arm's
    // redundancy, may hold the pose with the last joint elsewhere. Judge it where it is and take
    // another symmetric grip, by the last joint alone, if the turn would reach a stop.
    a.room_checked = true;
    const ArmState& arm = in.arms[idx(s.side)];
    const Grip g = gripper_rotation(job.estimate, p.spoke_count, p.led_spoke_offset_rad, arm.gripper.linear(),
                                    wrist_room(c, arm, s.side));
    if (g.has_room && std::abs(g.roll_rad) > kRegripMinRoll) {
      a.pre_approach.linear() = g.rotation;
      a.inserted.linear() = g.rotation;
      a.wrist_first = true;
      a.wrist_roll = g.roll_rad;
      request(c, ArmMode::kTurn, ToolFrame::kGripper, a.pre_approach, p.turn_speed_rad_s, a.wrist_roll, true);
      return stay();
    }
  }
  s.turn.ref_angle = wheel_angle(c, job.estimate.led_base) +
                     (a.refine_led_count > 0 ? a.refine_led_sum / a.refine_led_count : 0.0);
  job.inside_wheel = true;
  a.approach_shift.setZero();
  request(c, ArmMode::kLine, ToolFrame::kGripper, a.inserted, p.approach_speed_m_s, 0.0, true);
  return go_to(State::kApproach, Reason::kAligned);
}

}  // namespace fsm::detail
