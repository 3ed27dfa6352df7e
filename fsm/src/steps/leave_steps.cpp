// Step 6d and what follows a job: back to the looking pose (Return, and Aborting once out of the
// wheel), T_wait watching the panel, and Park, the other arm out of the working one's way.
#include "kinematics/arm_clearance.hpp"
#include "steps/step_context.hpp"

namespace fsm::detail {

bool request_return(StepContext& c, bool start) noexcept {
  // Back to the posture step 5 started from, in joint space (the way a planned alignment came:
  // from the standoff a servo on another wrist branch might not find its way), out along the
  // camera's view axis as step 3 came in, then the looking pose.
  // The joint-space part starts a little further back along the wheel's axis, clear of it and
  // of its neighbours.
  StepState& s = c.s;
  ReturnState& r = s.ret;
  JobContext& job = c.job;
  const MachineParams& p = c.p;
  const Inputs& in = c.in;
  if (start) r.phase = job.has_q_back ? ReturnPhase::kBackOff : ReturnPhase::kLookingPlanned;
  if (r.phase == ReturnPhase::kBackOff) {
    const Pose& pre = s.align.pre_approach;
    Pose back = pre;
    back.translation() -= p.return_backoff_m * pre.linear().col(2);
    request(c, ArmMode::kLine, ToolFrame::kGripper, back, p.approach_speed_m_s * 2.0, 0.0, start);
    // It ends where it closes on the other arm, leaving room for the way back.
    if (start) r.apart_start = in.arms_apart_m;
    const bool closing = kinematics::closing_on(in.arms_apart_m, r.apart_start, p.arm_near_m);
    if (!start && (motion_reached(c) || motion_unreachable(c) || closing)) {
      r.phase = ReturnPhase::kJointWayBack;
      s.arm.joint_target = job.q_back;
      request(c, ArmMode::kJoint, ToolFrame::kGripper, s.looking, 0.0, 0.0, true);
    }
    return false;
  }
  // These two end where step 5 began: the zoom pose of step 3.
  const bool came_back_to_zoom =
      r.phase == ReturnPhase::kJointWayBack || r.phase == ReturnPhase::kServoWayBack;
  if (r.phase == ReturnPhase::kJointWayBack) {
    request(c, ArmMode::kJoint, ToolFrame::kGripper, s.looking, 0.0, 0.0, false);
    if (!motion_reached(c) && !motion_unreachable(c)) return false;
    job.has_q_back = false;
    // No joint-space way back (its path passed the other arm): the servo retraces step 5's way
    // out to where it began, under the guard.
    r.phase = motion_unreachable(c) ? ReturnPhase::kServoWayBack : ReturnPhase::kLookingPlanned;
    if (r.phase == ReturnPhase::kServoWayBack) {
      request(c, ArmMode::kPose, ToolFrame::kGripper, job.back_pose, 0.0, 0.0, true);
      return false;
    }
  } else if (r.phase == ReturnPhase::kServoWayBack) {
    request(c, ArmMode::kPose, ToolFrame::kGripper, job.back_pose, 0.0, 0.0, false);
    if (!motion_reached(c) && !motion_unreachable(c)) return false;
    r.phase = ReturnPhase::kLookingPlanned;
  } else if (r.phase == ReturnPhase::kOutAlongView) {
    request(c, ArmMode::kLine, ToolFrame::kCamera, r.via_out, p.approach_speed_m_s * 2.0, 0.0, false);
    const bool closing = kinematics::closing_on(in.arms_apart_m, r.apart_start, p.arm_near_m);
    if (!motion_reached(c) && !motion_unreachable(c) && !closing) return false;
    r.phase = ReturnPhase::kLookingPlanned;
  } else if (r.phase == ReturnPhase::kLookingPlanned && !start && motion_unreachable(c)) {
    // No planned way (every posture's joint path passed the other arm, or the guard stopped its
    // retreat next to it): once more by the servo's own way, which the guard watches too.
    r.phase = ReturnPhase::kLookingServo;
    request(c, ArmMode::kPose, ToolFrame::kCamera, s.looking, 0.0, 0.0, true);
    return false;
  } else {
    request(c, ArmMode::kPose, ToolFrame::kCamera, s.looking, 0.0, 0.0, start);
    s.arm.plan = r.phase == ReturnPhase::kLookingPlanned;
    return !start;
  }
  if (r.phase == ReturnPhase::kLookingPlanned && came_back_to_zoom && p.zoom_via_m > 0.0) {
    // Back where step 3 ended: out along the view axis first, the way step 3 came in. Its
    // straight line to the looking pose can pass the wheel above a steep lower valve.
    r.phase = ReturnPhase::kOutAlongView;
    r.via_out = in.arms[idx(s.side)].camera;
    r.via_out.translation() -= p.zoom_via_m * r.via_out.linear().col(2);
    r.apart_start = in.arms_apart_m;
    request(c, ArmMode::kLine, ToolFrame::kCamera, r.via_out, p.approach_speed_m_s * 2.0, 0.0, true);
    return false;
  }
  // The looking pose, planned.
  request(c, ArmMode::kPose, ToolFrame::kCamera, s.looking, 0.0, 0.0, true);
  s.arm.plan = true;
  return false;
}

bool request_park(StepContext& c, bool start) noexcept {
  StepState& s = c.s;
  ParkState& park = s.park;
  if (!start) {
    if (!motion_reached(c) && !motion_unreachable(c)) return false;
    // A phase that stalls is left for the next: the joint-space moves end at known postures.
    switch (park.phase) {
      case ParkPhase::kBackOut:
        park.phase = c.job.has_q_back ? ParkPhase::kJointWayBack : ParkPhase::kFold;
        break;
      case ParkPhase::kJointWayBack:
        park.phase = ParkPhase::kFold;
        break;
      case ParkPhase::kFold:
        park.phase = ParkPhase::kToPosture;
        break;
      case ParkPhase::kToPosture:
        return motion_reached(c);
    }
  }
  const ArmState& a = c.in.arms[idx(s.side)];
  const kinematics::JointVector& park_q = c.p.park_q[idx(s.side)];
  if (park.phase == ParkPhase::kBackOut) {
    Pose back = a.gripper;
    back.translation() -= c.p.park_backoff_m * a.gripper.linear().col(2);
    request(c, ArmMode::kLine, ToolFrame::kGripper, back, c.p.approach_speed_m_s * 2.0, 0.0, true);
    s.arm.stall_s = kBackoffStallS;  // stopped by a limit (s1, from the zoom pose): out far enough
    return false;
  }
  // Then joint space: to q_back (the way a planned alignment came), the arm folded where it
  // stands (shoulder and elbow as parked: the hand comes back towards the robot), the park posture.
  if (park.phase == ParkPhase::kJointWayBack) {
    s.arm.joint_target = c.job.q_back;
  } else if (park.phase == ParkPhase::kFold) {
    s.arm.joint_target = a.q;
    s.arm.joint_target[1] = park_q[1];
    s.arm.joint_target[3] = park_q[3];
  } else {
    s.arm.joint_target = park_q;
  }
  request(c, ArmMode::kJoint, ToolFrame::kGripper, a.gripper, 0.0, 0.0, true);
  return false;
}

StepOutcome step_return(StepContext& c) noexcept {
  if (!request_return(c, false)) return stay();
  // The valve is turned: a looking pose the arm cannot reach (step 2 may have found the LEDs
  // before getting there) ends the job where the arm stands, clear of the wheel.
  if (!motion_reached(c) && !motion_unreachable(c)) return stay();
  hold(c.s);
  return finish_job(true, Reason::kJobDone, go_to(State::kWait, Reason::kReturned));
}

StepOutcome step_wait(StepContext& c) noexcept {
  hold(c.s);
  if (c.jobs_waiting && c.new_hand && valve_in_view(c.hand)) {
    // A valve lit on the panel the camera watches: straight to Arm Search (sec. 4).
    request(c, ArmMode::kPose, ToolFrame::kCamera, c.s.looking, 0.0, 0.0, true);
    return next_job(State::kArmSearch);
  }
  if (c.in_state <= c.p.t_wait_s) return stay();
  return c.jobs_waiting ? next_job(State::kHeadSearch) : go_to(State::kIdle, Reason::kNoMoreJobs);
}

StepOutcome step_park(StepContext& c) noexcept {
  StepState& s = c.s;
  const bool parked = request_park(c, false);
  if (s.park.phase == ParkPhase::kToPosture && motion_unreachable(c)) {
    // Not out of the way: the working arm must not start. Nothing was turned; the parked arm
    // holds where it stalled.
    hold(s);
    return finish_job(false, Reason::kParkUnreachable, go_to(State::kIdle, Reason::kParkUnreachable));
  }
  if (!parked) return stay();
  s.park.parked[idx(s.side)] = true;
  s.park.worked_across[idx(s.side)] = false;
  return start_arm_search(c, s.park.next_side, Reason::kArmParked, s.park.then_joint_space);
}

StepOutcome step_abort(StepContext& c) noexcept {
  StepState& s = c.s;
  JobContext& job = c.job;
  if (s.abort.phase == AbortPhase::kAlongLine) {
    // Inside or near the wheel: leave along the approach line first.
    request(c, ArmMode::kLine, ToolFrame::kGripper, s.align.pre_approach, c.p.approach_speed_m_s, 0.0, false);
    if (motion_reached(c) || motion_unreachable(c)) {
      job.inside_wheel = false;
      s.abort.phase = AbortPhase::kReturn;
      (void)request_return(c, true);  // its start: the pose part is not under way yet
    }
    return stay();
  }
  if (!request_return(c, false)) return stay();
  if (!motion_reached(c) && !motion_unreachable(c)) return stay();
  // A make-up turn's wheel switched off: the operator took the first turn as done.
  const bool success = job.turn_made_up && s.abort.reason == Reason::kValveSwitchedOff;
  if (c.jobs_waiting) return finish_job(success, s.abort.reason, next_job(State::kHeadSearch));
  hold(s);
  return finish_job(success, s.abort.reason, go_to(State::kIdle, Reason::kAborted));
}

}  // namespace fsm::detail
