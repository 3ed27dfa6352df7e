#include "fsm/machine.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "kinematics/arm_clearance.hpp"

namespace fsm {

using kinematics::Pose;
using kinematics::Side;
using kinematics::ToolFrame;

namespace {

constexpr int idx(Side s) {
  return static_cast<int>(s);
}
constexpr Side other(Side s) {
  return s == Side::kLeft ? Side::kRight : Side::kLeft;
}
// Symmetric grips lie a spoke gap apart; a roll below this is the grip held, not another.
constexpr double kRegripMinRoll = 0.2;
// A standoff normal this far from step 4's is the planar ambiguity's other branch (about 15 deg
// away at the standoff), not a better look; step 4's filtered normals are within ~5 deg.
constexpr double kRefineNormalGate = 0.15;
// A wheel centre seen this near the estimate's is that wheel: two wheels stand at least a
// diameter (0.11 m) apart, and step 4's estimate is within about 13 mm [m].
constexpr double kSameWheelM = 0.03;
// The four LEDs look alike every quarter turn [rad].
constexpr double kLedPeriodRad = M_PI / 2.0;
// An arm whose joints are all this near a posture stands at it [rad].
constexpr double kAtPostureRad = 0.02;
// A park's back-off that makes no progress this long has gone as far as the arm goes.
constexpr double kBackoffStallS = 0.5;
// A zoom converged this long without centring the wheel has gone as far as the arm goes [s]
// (centring takes well under a second once converged).
constexpr double kCentringSettleS = 3.0;

bool job_valid(const Job& j, const MachineParams& p, const char** why) {
  if (j.valve.panel < 1 || j.valve.panel > p.panels) {
    *why = "unknown panel";
    return false;
  }
  if (j.valve.valve < 1 || j.valve.valve > p.valves_per_panel) {
    *why = "unknown valve";
    return false;
  }
  if (!std::isfinite(j.angle_rad) || j.angle_rad <= 0.0 || j.angle_rad > p.max_turn_rad) {
    *why = "turn angle out of range";
    return false;
  }
  return true;
}

}  // namespace

void Machine::go(State to, Reason why, const Inputs& in, Outputs& out) noexcept {
  out.transition = {true, state_, to, why, in.t};
  state_ = to;
  last_reason_ = why;
  if (to == State::kArmSearch) {
    // This arm leaves where it stood for a panel: no longer parked, across if not its own side's.
    parked_[idx(side_)] = false;
    worked_across_[idx(side_)] = valve_side() != side_;
    search_shift_ = 0;
    plan_looking_ = false;
    retreat_ = Retreat::kUndecided;
  }
  entered_t_ = in.t;
  reached_t_ = -1.0;
  last_leds_t_ = in.t;
  stale_hold_ = false;
}

void Machine::request(ArmMode mode, ToolFrame frame, const Pose& target, double speed, double turn_rad,
                      bool new_motion) noexcept {
  if (new_motion || arm_.mode != mode || arm_.frame != frame || arm_.side != side_) {
    arm_.id = next_request_id_++;
    reached_t_ = -1.0;
  }
  arm_.side = side_;
  arm_.mode = mode;
  arm_.frame = frame;
  arm_.target = target;
  arm_.speed = speed;
  arm_.turn_rad = turn_rad;
  // Planned only where the servo's own way is known not to do or may not (request_alignment,
  // request_looking, a stalled zoom, the return): a joint-space move from afar can swing the hand
  // through a panel, one from the zoom pose stays short.
  arm_.plan = false;
  arm_.joint_space = false;
  arm_.has_line_end = false;
  arm_.stall_s = 0.0;
  const bool fine = frame == ToolFrame::kGripper;  // alignment, lines: the gripper frame
  arm_.position_tolerance_m = fine ? params_.fine_position_tolerance_m : params_.coarse_position_tolerance_m;
  arm_.orientation_tolerance_rad =
      fine ? params_.fine_orientation_tolerance_rad : params_.coarse_orientation_tolerance_rad;
}

void Machine::request_alignment(bool new_motion) noexcept {
  request(ArmMode::kPose, ToolFrame::kGripper, pre_approach_, 0.0, 0.0, new_motion);
  // The posture must also leave the straight line into the wheel inside the limits (step 6a).
  arm_.plan = true;
  arm_.has_line_end = true;
  arm_.line_end = inserted_;
  arm_.turn_after_rad = whole_turn_rad();
}

bool Machine::next_grip() noexcept {
  if (++grips_tried_ >= params_.spoke_count) return false;
  const double step = 2.0 * M_PI / params_.spoke_count;
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(step, pre_approach_.linear().col(2)).toRotationMatrix() * pre_approach_.linear();
  pre_approach_.linear() = r;
  inserted_.linear() = r;
  return true;
}

kinematics::Pose Machine::zoom_target(const Inputs& in) const noexcept {
  const double distance = params_.zoom_distance_m + (zoom_via_done_ ? 0.0 : params_.zoom_via_m);
  return zoom_pose(zoom_valve_, zoom_normal_, distance, zoom_seen_from_, in.arms[idx(side_)].camera.linear(),
                   params_.zoom_frontal_weight);
}

double Machine::whole_turn_rad() const noexcept {
  // The asked angle, the play, and what a slip may add (step 6b); cw is positive about the tool.
  return (job_.direction == Direction::kClockwise ? 1.0 : -1.0) *
         (turn_goal_rad_ + turn_play_now_rad_ + params_.max_turn_extra_rad);
}

WristRoom Machine::wrist_room(const ArmState& arm, Side side) const noexcept {
  WristRoom room;
  room.q_now = arm.q[6];
  room.lower = params_.wrist_lower_rad[idx(side)];
  room.upper = params_.wrist_upper_rad[idx(side)];
  room.axis_sign = params_.wrist_axis_sign[idx(side)];
  room.turn_rad = whole_turn_rad();
  return room;
}

bool Machine::same_wheel(const HandView& hand) const noexcept {
  return valve_in_view(hand) && (hand.p_base - estimate_.p_base).norm() < kSameWheelM;
}

double Machine::wheel_angle(const Eigen::Vector3d& led_base) const noexcept {
  const Eigen::Vector3d n = estimate_.n_base.normalized();
  const Eigen::Vector3d ref = n.unitOrthogonal();
  return std::atan2(led_base.dot(n.cross(ref)), led_base.dot(ref));
}

bool Machine::verify_turn(const Inputs& in, bool new_hand, const HandView& hand, Outputs& out) noexcept {
  // Most turns are not watched (the fingers hide the LEDs) and the fingers' free play before they
  // push spreads the wheel's turn by +-10 deg: from the standoff the camera sees the whole wheel
  // again. Its LEDs against those seen from there before the line (one of four alike: the error
  // taken within a quarter turn) say how far it went.
  if (!job_turned_ || turn_made_up_ || params_.turn_verify_short_rad <= 0.0) return false;
  if (!verifying_) {
    verifying_ = true;
    verify_t0_ = in.t;
    verify_count_ = 0;
    verify_sum_ = 0.0;
  }
  const double sign = job_.direction == Direction::kClockwise ? -1.0 : 1.0;  // about n
  // Only this wheel counts: turned far enough for the operator it goes dark, and the next one may
  // light in the same view.
  if (new_hand && same_wheel(hand)) {
    verify_sum_ +=
        std::remainder(wheel_angle(hand.led_base) - turn_ref_angle_ - sign * turn_goal_rad_, kLedPeriodRad);
    ++verify_count_;
  }
  if (verify_count_ < std::max(1, params_.refine_samples)) {
    if (in.t - verify_t0_ <= params_.switched_off_s) return true;
    verifying_ = false;  // no view of it: back as planned
    return false;
  }
  verifying_ = false;
  const double short_by = -sign * verify_sum_ / verify_count_;
  if (short_by <= params_.turn_verify_short_rad) return false;
  // In again for the rest: a fresh estimate from here (the spokes have moved), a grip between
  // them, the line and a turn of what is missing, plus the play this wheel showed (the fingers
  // start mid-gap again), at most twice the configured.
  turn_made_up_ = true;
  turn_play_now_rad_ = std::min(turn_play_now_rad_ + turn_extra_rad_ + short_by, 2.0 * params_.turn_play_rad);
  turn_goal_rad_ = short_by;
  filter_.clear();
  go(State::kPoseEstimation, Reason::kTurnShort, in, out);
  same_wheel_t_ = in.t;
  hold();
  return true;
}

bool Machine::request_return(const Inputs& in, bool start) noexcept {
  // Back to the posture step 5 started from, in joint space (the way a planned alignment came:
  // from the standoff a servo on another wrist branch might not find its way), out along the
  // camera's view axis as step 3 came in, then the looking pose.
  // The joint-space part starts a little further back along the wheel's axis, clear of it and
  // of its neighbours.
  if (start) return_phase_ = has_q_back_ ? 0 : 3;
  if (return_phase_ == 0) {
    kinematics::Pose back = pre_approach_;
    back.translation() -= params_.return_backoff_m * pre_approach_.linear().col(2);
    request(ArmMode::kLine, ToolFrame::kGripper, back, params_.approach_speed_m_s * 2.0, 0.0, start);
    // It ends where it closes on the other arm, leaving room for the way back.
    if (start) return_apart_start_ = in.arms_apart_m;
    const bool closing = kinematics::closing_on(in.arms_apart_m, return_apart_start_, params_.arm_near_m);
    if (!start && (motion_reached(in) || motion_unreachable(in) || closing)) {
      return_phase_ = 1;
      arm_.joint_target = q_back_;
      request(ArmMode::kJoint, ToolFrame::kGripper, looking_, 0.0, 0.0, true);
    }
    return false;
  }
  // Phases 1 and 2 end where step 5 began: the zoom pose of step 3.
  const bool came_back_to_zoom = return_phase_ == 1 || return_phase_ == 2;
  if (return_phase_ == 1) {
    request(ArmMode::kJoint, ToolFrame::kGripper, looking_, 0.0, 0.0, false);
    if (!motion_reached(in) && !motion_unreachable(in)) return false;
    has_q_back_ = false;
    // No joint-space way back (its path passed the other arm): the servo retraces step 5's way
    // out to where it began, under the guard.
    return_phase_ = motion_unreachable(in) ? 2 : 3;
    if (return_phase_ == 2) {
      request(ArmMode::kPose, ToolFrame::kGripper, back_pose_, 0.0, 0.0, true);
      return false;
    }
  } else if (return_phase_ == 2) {
    request(ArmMode::kPose, ToolFrame::kGripper, back_pose_, 0.0, 0.0, false);
    if (!motion_reached(in) && !motion_unreachable(in)) return false;
    return_phase_ = 3;
  } else if (return_phase_ == 5) {
    request(ArmMode::kLine, ToolFrame::kCamera, via_out_, params_.approach_speed_m_s * 2.0, 0.0, false);
    const bool closing = kinematics::closing_on(in.arms_apart_m, return_apart_start_, params_.arm_near_m);
    if (!motion_reached(in) && !motion_unreachable(in) && !closing) return false;
    return_phase_ = 3;
  } else if (return_phase_ == 3 && !start && motion_unreachable(in)) {
    // No planned way (every posture's joint path passed the other arm, or the guard stopped its
    // retreat next to it): once more by the servo's own way, which the guard watches too.
    return_phase_ = 4;
    request(ArmMode::kPose, ToolFrame::kCamera, looking_, 0.0, 0.0, true);
    return false;
  } else {
    request(ArmMode::kPose, ToolFrame::kCamera, looking_, 0.0, 0.0, start);
    arm_.plan = return_phase_ == 3;
    return !start;
  }
  if (return_phase_ == 3 && came_back_to_zoom && params_.zoom_via_m > 0.0) {
    // Back where step 3 ended: out along the view axis first, the way step 3 came in. Its
    // straight line to the looking pose can pass the wheel above a steep lower valve.
    return_phase_ = 5;
    via_out_ = in.arms[idx(side_)].camera;
    via_out_.translation() -= params_.zoom_via_m * via_out_.linear().col(2);
    return_apart_start_ = in.arms_apart_m;
    request(ArmMode::kLine, ToolFrame::kCamera, via_out_, params_.approach_speed_m_s * 2.0, 0.0, true);
    return false;
  }
  // Phase 3 begins: the looking pose, planned.
  request(ArmMode::kPose, ToolFrame::kCamera, looking_, 0.0, 0.0, true);
  arm_.plan = true;
  return false;
}

void Machine::ask_reach(const Inputs& in, Side side, Outputs& out) const noexcept {
  // Step 5's poses as they would be from the estimate so far, for `side`'s arm.
  ValveEstimate e;
  e.valid = true;
  e.p_base = zoom_valve_;
  e.n_base = zoom_normal_;
  e.led_base = zoom_led_;
  const ArmState& a = in.arms[idx(side)];
  const WristRoom room = wrist_room(a, side);
  const Grip g =
      gripper_rotation(e, params_.spoke_count, params_.led_spoke_offset_rad, a.gripper.linear(), room);
  ReachQuery& q = out.reach;
  q.ask = true;
  q.side = side;
  q.target = alignment_pose(e, params_.approach_standoff_m, g.rotation);
  q.line_end = insertion_pose(e, params_.insertion_depth_m - params_.approach_margin_m, g.rotation);
  q.turn_after_rad = room.turn_rad;
  q.rolls = params_.spoke_count;
  q.roll_step_rad = 2.0 * M_PI / params_.spoke_count;
  q.good_margin = params_.reach_good_margin;
}

void Machine::request_looking(bool new_motion) noexcept {
  request(ArmMode::kPose, ToolFrame::kCamera, shifted_looking_pose(), 0.0, 0.0, new_motion);
  // The looks from beside it are short moves from a posture that reached the looking pose.
  arm_.plan = plan_looking_ && search_shift_ == 0;
  arm_.joint_space = arm_.plan;
}

kinematics::Pose Machine::shifted_looking_pose() const noexcept {
  if (search_shift_ == 0) return looking_;
  // Beside (horizontally, across the bearing) and above or below the looking position.
  const Eigen::Vector3d across(-std::sin(theta_), std::cos(theta_), 0.0);
  const double s = params_.search_shift_m;
  const Eigen::Vector3d offsets[kSearchShifts] = {
      s * across, -s * across, 0.75 * s * Eigen::Vector3d::UnitZ(), -0.75 * s * Eigen::Vector3d::UnitZ()};
  kinematics::Pose p = looking_;
  p.translation() += offsets[search_shift_ - 1];
  return p;
}

void Machine::hold() noexcept {
  if (arm_.mode != ArmMode::kHold) {
    arm_.id = next_request_id_++;
    arm_.mode = ArmMode::kHold;
  }
}

bool Machine::motion_reached(const Inputs& in) const noexcept {
  return in.motion.request_id == arm_.id && in.motion.reached;
}

bool Machine::motion_unreachable(const Inputs& in) const noexcept {
  return in.motion.request_id == arm_.id && in.motion.unreachable;
}

void Machine::finish_job(bool success, Reason why, Outputs& out) noexcept {
  if (!job_active_) return;
  out.job_result = {true, job_, success, why};
  job_active_ = false;
}

void Machine::start_next_job(const Inputs& in, Outputs& out, State first) noexcept {
  job_ = queue_.front();
  queue_.pop();
  job_active_ = true;
  job_turned_ = false;
  turn_goal_rad_ = job_.angle_rad;
  turn_play_now_rad_ = params_.turn_play_rad;
  turn_made_up_ = false;
  verifying_ = false;
  search_attempts_ = 0;
  tried_other_arm_ = false;
  zoom_lost_ = false;
  regrip_ = false;
  swap_after_retract_ = false;
  inside_wheel_ = false;
  has_q_back_ = false;
  normal_vote_.reset();
  estimate_ = {};
  go(first, first == State::kHeadSearch ? Reason::kNewJob : Reason::kValveOnSamePanel, in, out);
}

void Machine::abort_job(Reason why, bool leave_along_line, const Inputs& in, Outputs& out,
                        Reason transition) noexcept {
  abort_reason_ = why;
  abort_phase_ = leave_along_line ? 0 : 1;
  go(State::kAborting, transition == Reason::kNone ? why : transition, in, out);
}

void Machine::try_other_arm(const Inputs& in, Outputs& out) noexcept {
  if (!tried_other_arm_) {
    tried_other_arm_ = true;
    zoom_lost_ = false;  // that arm's own zoom gets its own second chance
    // The arm swapped in stands where its own last job left it, often at a looking pose on its own
    // side: the servo's way across to the other panel passes near the wrist's singularity, where
    // the damped law bounced and ran s1 and e0 into their limits (the schedule, seeds 1 and 3).
    start_arm_search(in, out, other(side_), Reason::kUnreachable, true);
  } else {
    abort_job(Reason::kNoArmCanReach, inside_wheel_, in, out);
  }
}

void Machine::start_arm_search(const Inputs& in, Outputs& out, Side side, Reason why,
                               bool joint_space) noexcept {
  const Side o = other(side);
  const bool across = valve_side() != side;
  // Across, the arm works where the other rests; on its own side, only an arm that worked across
  // still stands there.
  if (across ? !parked_[idx(o)] : worked_across_[idx(o)]) {
    // The arm that was working, swapped out from step 3 on (zoom, alignment, after a retract),
    // may have its hand near the wheel: it backs out along its own axis before any joint-space
    // swing. One at a looking pose or at rest does not.
    const bool near_wheel = side_ == o && state_ != State::kArmSearch && state_ != State::kHeadSearch;
    // An arm still at the posture step 5 began from (its plan found no way) has no way to retrace:
    // going back there after backing out would take it towards the wheel again.
    if (has_q_back_ && (in.arms[idx(o)].q - q_back_).cwiseAbs().maxCoeff() < kAtPostureRad)
      has_q_back_ = false;
    park_phase_ = near_wheel ? 0 : has_q_back_ ? 1 : 2;
    side_ = o;
    park_next_side_ = side;
    park_then_joint_space_ = joint_space;
    go(State::kPark, why, in, out);
    request_park(in, true);
    return;
  }
  side_ = side;
  has_q_back_ = false;  // a posture of step 5, of the arm that worked before, if any
  looking_ =
      looking_pose(theta_, params_.looking_radius_m, params_.looking_height_m, params_.looking_pitch_rad);
  go(State::kArmSearch, why, in, out);
  plan_looking_ = joint_space;
  request_looking(true);
}

bool Machine::request_park(const Inputs& in, bool start) noexcept {
  if (!start) {
    if (!motion_reached(in) && !motion_unreachable(in)) return false;
    // A phase that stalls is left for the next: the joint-space moves end at known postures.
    if (park_phase_ == 3) return motion_reached(in);
    park_phase_ = park_phase_ == 0 && has_q_back_ ? 1 : std::max(park_phase_ + 1, 2);
  }
  const ArmState& a = in.arms[idx(side_)];
  const kinematics::JointVector& park = params_.park_q[idx(side_)];
  if (park_phase_ == 0) {
    kinematics::Pose back = a.gripper;
    back.translation() -= params_.park_backoff_m * a.gripper.linear().col(2);
    request(ArmMode::kLine, ToolFrame::kGripper, back, params_.approach_speed_m_s * 2.0, 0.0, true);
    arm_.stall_s = kBackoffStallS;  // stopped by a limit (s1, from the zoom pose): out far enough
    return false;
  }
  // Then joint space: to q_back_ (the way a planned alignment came), the arm folded where it
  // stands (shoulder and elbow as parked: the hand comes back towards the robot), the park posture.
  if (park_phase_ == 1) {
    arm_.joint_target = q_back_;
  } else if (park_phase_ == 2) {
    arm_.joint_target = a.q;
    arm_.joint_target[1] = park[1];
    arm_.joint_target[3] = park[3];
  } else {
    arm_.joint_target = park;
  }
  request(ArmMode::kJoint, ToolFrame::kGripper, a.gripper, 0.0, 0.0, true);
  return false;
}

void Machine::handle_command(const Inputs& in, Outputs& out) noexcept {
  const Command& c = in.command;
  if (c.kind == CommandKind::kNone) return;
  CommandAck& ack = out.ack;
  ack.happened = true;
  ack.command_id = c.id;
  ack.accepted = false;
  switch (c.kind) {
    case CommandKind::kTarget: {
      if (c.job_count <= 0 || c.job_count > Command::kMaxJobs) {
        ack.why = "a target needs 1 to 16 valves";
        return;
      }
      if (queue_.size() + c.job_count > JobQueue::kCapacity) {
        ack.why = "job queue full";
        return;
      }
      for (int i = 0; i < c.job_count; ++i) {
        if (!job_valid(c.jobs[i], params_, &ack.why)) return;
      }
      for (int i = 0; i < c.job_count; ++i) {
        Job j = c.jobs[i];
        j.id = next_job_id_++;
        queue_.push(j);
      }
      ack.accepted = true;
      return;
    }
    case CommandKind::kPause:
      if (state_ == State::kIdle || state_ == State::kPaused || state_ == State::kFault) {
        ack.why = state_ == State::kPaused ? "already paused" : "nothing to pause";
        return;
      }
      resume_state_ = state_;
      held_request_ = arm_;
      hold();
      ack.accepted = true;
      go(State::kPaused, Reason::kPauseCommand, in, out);
      return;
    case CommandKind::kResume:
      if (state_ == State::kPaused) {
        ack.accepted = true;
        go(resume_state_, Reason::kResumeCommand, in, out);
        // Re-issue what was interrupted as a new motion: lines re-plan from where the arm is.
        arm_ = held_request_;
        arm_.id = next_request_id_++;
        return;
      }
      if (state_ == State::kFault) {
        if (in.faults != 0) {
          ack.why = "fault still active";
          return;
        }
        ack.accepted = true;
        abort_job(Reason::kFault, inside_wheel_, in, out, Reason::kFaultCleared);
        return;
      }
      ack.why = "not paused";
      return;
    case CommandKind::kAbort:
      if (!job_active_ || state_ == State::kAborting || state_ == State::kFault) {
        ack.why = state_ == State::kAborting ? "already aborting" : "no job to abort";
        return;
      }
      ack.accepted = true;
      abort_job(Reason::kAbortCommand, inside_wheel_, in, out);
      return;
    case CommandKind::kStop:
      ack.accepted = true;
      queue_.clear();
      finish_job(false, Reason::kStopCommand, out);
      hold();
      out.head = {};
      go(State::kIdle, Reason::kStopCommand, in, out);
      return;
    case CommandKind::kNone:
      return;
  }
}

void Machine::head_search(const Inputs& in, Outputs& out) noexcept {
  hold();
  const HeadView& h = in.head;
  if (!h.fresh) {
    // Never sweep on, or stop, on stale data: hold the head where it is.
    out.head = {true, in.head_angle, 0.0};
    return;
  }
  if (h.lit_sets > 1) {
    // A1 broken: refuse to guess which valve is meant; hold and report.
    if (!multiple_lit_) out.notice = Reason::kMultipleLitValves;
    multiple_lit_ = true;
    out.head = {true, in.head_angle, 0.0};
    return;
  }
  multiple_lit_ = false;
  if (h.lit_sets == 1 && h.in_roi) {
    theta_ = h.bearing_rad;
    tried_other_arm_ = false;
    out.head = {true, in.head_angle, 0.0};
    start_arm_search(in, out, valve_side(), Reason::kValveFoundInRoi, false);
    return;
  }
  // A set in view outside R: turn towards it rather than on the way the sweep goes (seconds
  // saved when the last job left the head facing the other panel).
  if (h.lit_sets == 1 && h.bearing_rad > params_.head_sweep_min_rad &&
      h.bearing_rad < params_.head_sweep_max_rad) {
    head_direction_ = h.bearing_rad > in.head_angle ? 1.0 : -1.0;
  }
  // Sweep back and forth over the configured range (the paper: pi to -pi and back).
  const double target = head_direction_ > 0 ? params_.head_sweep_max_rad : params_.head_sweep_min_rad;
  if (std::abs(in.head_angle - target) < 0.01) head_direction_ = -head_direction_;
  out.head = {true, head_direction_ > 0 ? params_.head_sweep_max_rad : params_.head_sweep_min_rad,
              params_.head_speed_rad_s};
}

void Machine::step(const Inputs& in, Outputs& out) noexcept {
  // Field by field, not out = Outputs{}: that built 800 bytes on the stack and copied them every
  // tick, clearing out.arm only to overwrite it below. A field added to Outputs is reset here.
  out.head = {false, in.head_angle, 0.0};
  out.transition = {};
  out.job_result = {};
  out.ack = {};
  out.notice = Reason::kNone;
  out.reach = {};
  step_states(in, out);
  out.arm = arm_;
}

void Machine::step_states(const Inputs& in, Outputs& out) noexcept {
  if (in.faults != 0 && state_ != State::kFault) {
    resume_state_ = state_;
    hold();
    go(State::kFault, Reason::kFault, in, out);
  }
  handle_command(in, out);

  HandView hand = in.hands[idx(side_)];
  const bool new_hand = hand.fresh && hand.seq != last_hand_seq_;
  if (new_hand && valve_in_view(hand) &&
      (state_ == State::kArmSearch || state_ == State::kZoom || state_ == State::kPoseEstimation)) {
    // Steps 2-4 see the wheel from changing viewpoints: they settle the planar ambiguity.
    normal_vote_.add(hand.n_base, hand.n_mirror_base);
  }
  if (valve_in_view(hand)) hand.n_base = normal_vote_.choose(hand.n_base, hand.n_mirror_base);
  if (hand.fresh) last_hand_seq_ = hand.seq;
  if (valve_in_view(hand)) last_leds_t_ = in.t;

  // Steps that move on vision hold the arm while the active camera's data is stale.
  const bool vision_guided = state_ == State::kArmSearch || state_ == State::kZoom ||
                             state_ == State::kPoseEstimation || state_ == State::kAlignment ||
                             state_ == State::kApproach;
  if (vision_guided && !hand.fresh) {
    if (!stale_hold_) {
      out.notice = Reason::kStaleMeasurement;
      held_request_ = arm_;
    }
    stale_hold_ = true;
    hold();
    return;
  }
  if (stale_hold_) {
    stale_hold_ = false;
    arm_ = held_request_;
    arm_.id = next_request_id_++;
  }

  const bool timed = state_ != State::kIdle && state_ != State::kHeadSearch && state_ != State::kWait &&
                     state_ != State::kPaused && state_ != State::kFault && state_ != State::kAborting;
  if (timed && in_state(in) > params_.step_timeout_s) {
    abort_job(Reason::kStepTimeout, inside_wheel_, in, out);
  }

  switch (state_) {
    case State::kIdle:
      hold();
      if (!queue_.empty()) start_next_job(in, out, State::kHeadSearch);
      return;

    case State::kHeadSearch:
      head_search(in, out);
      return;

    case State::kArmSearch: {
      if (retreat_ == Retreat::kUndecided) {
        const ArmState& a = in.arms[idx(side_)];
        const Eigen::Vector3d c = a.camera.translation();
        const double radius = std::hypot(c.x(), c.y());
        retreat_ = Retreat::kDone;
        if (a.valid && radius > params_.looking_radius_m + params_.retreat_beyond_m) {
          retreat_ = Retreat::kGoing;
          kinematics::Pose p = a.camera;
          p.translation() << c.x() * params_.looking_radius_m / radius,
              c.y() * params_.looking_radius_m / radius, params_.looking_height_m;
          request(ArmMode::kPose, ToolFrame::kCamera, p, 0.0, 0.0, true);
          return;
        }
        request_looking(true);
      }
      if (retreat_ == Retreat::kGoing) {
        if (!motion_reached(in) && !motion_unreachable(in)) return;
        retreat_ = Retreat::kDone;
        request_looking(true);
        return;
      }
      // Nothing seen from the looking pose for a while: look again from beside it (glare on the
      // panel or a spoke in front of an LED shifts against the wheel, which stands off the panel).
      if (reached_t_ >= 0.0 && search_shift_ < kSearchShifts && in.t - reached_t_ > params_.search_shift_s &&
          !(new_hand && valve_in_view(hand))) {
        ++search_shift_;
        request_looking(true);
        return;
      }
      request_looking(false);
      // Short of the looking pose but the valve in view is as good: the camera only has to see.
      if (motion_unreachable(in) && !(new_hand && valve_in_view(hand))) {
        if (!plan_looking_) {
          // Stalled on the servo's own way: once more, in joint space to an IK posture.
          plan_looking_ = true;
          request_looking(true);
          return;
        }
        try_other_arm(in, out);
        return;
      }
      if ((motion_reached(in) || motion_unreachable(in)) && reached_t_ < 0.0) reached_t_ = in.t;
      if (hand.lit_sets > 1 && hand.fresh) {
        if (!multiple_lit_) out.notice = Reason::kMultipleLitValves;
        multiple_lit_ = true;
      }
      if (reached_t_ >= 0.0 && new_hand && valve_in_view(hand)) {
        multiple_lit_ = false;
        zoom_valve_ = hand.p_base;
        zoom_normal_ = hand.n_base;
        zoom_led_ = hand.led_base;
        zoom_seen_from_ = in.arms[idx(side_)].camera.translation();
        zoom_valve_valid_ = true;
        if (zoom_lost_ && hand.p_cam.norm() <= params_.zoom_limit_factor * params_.zoom_distance_m) {
          // This arm's zoom lost the wheel once: estimate from here, where it sees it near enough.
          filter_.clear();
          go(State::kPoseEstimation, Reason::kZoomLimited, in, out);
          hold();
          return;
        }
        reach_check_ = tried_other_arm_ ? 3 : 0;  // an arm already swapped is not swapped back
        zoom_via_done_ = params_.zoom_via_m <= 0.0;
        plan_zoom_ = false;
        go(State::kZoom, Reason::kLedsFound, in, out);
        request(ArmMode::kPose, ToolFrame::kCamera, zoom_target(in), 0.0, 0.0, true);
        return;
      }
      if (reached_t_ >= 0.0 && in.t - reached_t_ > params_.occlusion_timeout_s) {
        if (++search_attempts_ >= params_.max_search_attempts) {
          abort_job(Reason::kLedsLost, false, in, out);
        } else {
          go(State::kHeadSearch, Reason::kLedsLost, in, out);
        }
      }
      return;
    }

    case State::kZoom: {
      // Once the estimate has settled a little: can this arm align and turn at all, and if not,
      // can the other? Swapping now saves the zoom, the estimate and the alignment of an arm
      // that would fail at step 5.
      if (reach_check_ == 0 && in_state(in) > params_.reach_check_after_s) {
        ask_reach(in, side_, out);
        reach_check_ = 1;
      } else if (reach_check_ == 1 && in.reach.answered) {
        // Reachable only at the limits (a wheel at the edge of this arm's space, demo left/d):
        // the alignment would servo long and end unreachable; the other arm may have room.
        reach_margin_ = in.reach.reachable ? in.reach.margin : -1.0;
        const bool roomy = in.reach.reachable && in.reach.margin >= params_.reach_good_margin;
        reach_check_ = roomy ? 3 : 2;
        if (!roomy) ask_reach(in, other(side_), out);
      } else if (reach_check_ == 2 && in.reach.answered) {
        reach_check_ = 3;
        if (in.reach.reachable && (reach_margin_ < 0.0 || in.reach.margin >= params_.reach_good_margin)) {
          try_other_arm(in, out);
          return;
        }
      }
      if (new_hand && valve_in_view(hand)) {
        // Closed loop: every new estimate refines the target; low-pass it against jitter.
        zoom_valve_ = zoom_valve_valid_ ? (0.7 * zoom_valve_ + 0.3 * hand.p_base).eval() : hand.p_base;
        zoom_normal_ =
            zoom_valve_valid_ ? (0.7 * zoom_normal_ + 0.3 * hand.n_base).normalized().eval() : hand.n_base;
        zoom_led_ = hand.led_base;
        zoom_valve_valid_ = true;
      }
      if (!zoom_via_done_ && (motion_reached(in) || motion_unreachable(in))) {
        // Out on the view axis: now straight in to d along it.
        zoom_via_done_ = true;
        request(ArmMode::kPose, ToolFrame::kCamera, zoom_target(in), 0.0, 0.0, true);
        return;
      }
      request(ArmMode::kPose, ToolFrame::kCamera, zoom_target(in), 0.0, 0.0, false);
      if (motion_unreachable(in)) {
        // Short of d, but near enough to estimate from (alignment works from any view): the
        // other arm would cost a whole new search for little more accuracy.
        if (new_hand && valve_in_view(hand) &&
            hand.p_cam.norm() <= params_.zoom_limit_factor * params_.zoom_distance_m) {
          filter_.clear();
          go(State::kPoseEstimation, Reason::kZoomLimited, in, out);
          hold();
          return;
        }
        if (!plan_zoom_) {
          plan_zoom_ = true;
          request(ArmMode::kPose, ToolFrame::kCamera, zoom_target(in), 0.0, 0.0, true);
          arm_.plan = true;
          arm_.joint_space = true;
          return;
        }
        try_other_arm(in, out);
        return;
      }
      if (in.t - last_leds_t_ > params_.occlusion_timeout_s) {
        if (!zoom_lost_) {
          // Once: back to the looking pose, which saw the wheel (the zoom's pose may turn the
          // camera away where the arm cannot follow); a second loss is a lost valve.
          zoom_lost_ = true;
          go(State::kArmSearch, Reason::kLedsLost, in, out);
          request(ArmMode::kPose, ToolFrame::kCamera, looking_, 0.0, 0.0, true);
          return;
        }
        go(State::kHeadSearch, Reason::kLedsLost, in, out);
        return;
      }
      if (motion_reached(in) && reached_t_ < 0.0) reached_t_ = in.t;
      if (motion_reached(in) && new_hand && valve_in_view(hand) &&
          std::hypot(hand.p_cam.x(), hand.p_cam.y()) < params_.centring_tolerance_m) {
        filter_.clear();
        go(State::kPoseEstimation, Reason::kCentred, in, out);
        hold();
        return;
      }
      if (reached_t_ >= 0.0 && in.t - reached_t_ > kCentringSettleS && new_hand && valve_in_view(hand) &&
          hand.p_cam.norm() <= params_.zoom_limit_factor * params_.zoom_distance_m) {
        // Converged within the coarse tolerance but not centred within the fine one, for good:
        // the arm holds the pose a few mm short at a limit. Estimate from here, as a zoom
        // stopped short does; waiting only ran into the step's timeout.
        filter_.clear();
        go(State::kPoseEstimation, Reason::kZoomLimited, in, out);
        hold();
      }
      return;
    }

    case State::kPoseEstimation: {
      hold();
      if (turn_made_up_) {
        // Step 6c's fresh estimate, of this wheel only. Gone dark, the operator took its turn as
        // done (another may have lit): back as after any turn.
        if (new_hand && same_wheel(hand)) {
          same_wheel_t_ = in.t;
          filter_.add(hand);
        }
        if (in.t - same_wheel_t_ > params_.switched_off_s) {
          go(State::kReturn, Reason::kValveSwitchedOff, in, out);
          request_return(in, true);
          return;
        }
      } else if (new_hand && valve_in_view(hand)) {
        filter_.add(hand);
      }
      if (in.t - last_leds_t_ > params_.occlusion_timeout_s) {
        go(State::kHeadSearch, Reason::kLedsLost, in, out);
        return;
      }
      if (filter_.size() >= params_.samples_per_estimate || filter_.size() >= SampleFilter::kCapacity) {
        const ValveEstimate e = filter_.result(params_.filter_gate_rad, params_.filter_sigmas,
                                               (params_.samples_per_estimate + 1) / 2, params_.spoke_count);
        filter_.clear();
        if (!e.valid) {
          go(State::kZoom, Reason::kEstimateRejected, in, out);
          return;
        }
        estimate_ = e;
        const Grip grip =
            gripper_rotation(estimate_, params_.spoke_count, params_.led_spoke_offset_rad,
                             in.arms[idx(side_)].gripper.linear(), wrist_room(in.arms[idx(side_)], side_));
        const Eigen::Matrix3d& r = grip.rotation;
        pre_approach_ = alignment_pose(estimate_, params_.approach_standoff_m, r);
        // d_t of sec. 6 less the security value.
        inserted_ = insertion_pose(estimate_, params_.insertion_depth_m - params_.approach_margin_m, r);
        go(State::kAlignment, Reason::kEstimateReady, in, out);
        if (!turn_made_up_) {  // a make-up turn starts at the standoff: the way back is the first one's
          q_back_ = in.arms[idx(side_)].q;
          back_pose_ = in.arms[idx(side_)].gripper;
          has_q_back_ = true;
        }
        grips_tried_ = 0;
        refine_left_ = params_.refine_samples;
        room_checked_ = false;
        refine_count_ = 0;
        refine_sum_.setZero();
        refine_led_count_ = 0;
        refine_led_sum_ = 0.0;
        refine_normal_count_ = 0;
        refine_normal_sum_.setZero();
        // A half turn of the wrist is made by the last joint alone, the way round that leaves
        // room for the turn; the pose servo then has only a small roll left.
        wrist_first_ = std::abs(grip.roll_rad) > kLargestServoRoll;
        wrist_roll_ = grip.roll_rad;
        if (wrist_first_) {
          request(ArmMode::kTurn, ToolFrame::kGripper, pre_approach_, params_.turn_speed_rad_s, wrist_roll_,
                  true);
        } else {
          request_alignment(true);
        }
      }
      return;
    }

    case State::kAlignment:
      // Judged at the standoff, where the camera faces the wheel (a planned joint-space move on
      // the way may turn it away).
      if (motion_reached(in) && hand.fresh && hand.lit_sets == 0 &&
          in.t - last_leds_t_ > params_.switched_off_s) {
        abort_job(Reason::kValveSwitchedOff, false, in, out);
        return;
      }
      if (wrist_first_) {
        request(ArmMode::kTurn, ToolFrame::kGripper, pre_approach_, params_.turn_speed_rad_s, wrist_roll_,
                false);
        if (!motion_reached(in)) return;
        wrist_first_ = false;
        request_alignment(true);
        return;
      }
      request_alignment(false);
      if (in.motion.request_id == arm_.id && in.motion.joint_started && has_q_back_ && !turn_made_up_) {
        // The way back retraces the joint-space part from its end to where it began (after the
        // retreat), not a straight joint path to the zoom posture, which can sweep a neighbour.
        q_back_ = in.motion.joint_from;
      }
      if (motion_unreachable(in)) {
        // The wheel's symmetry offers other grips (the fingers a spoke gap further round): each
        // asks another posture, and another room for the turn, of the arm.
        if (next_grip()) {
          request_alignment(true);
          return;
        }
        try_other_arm(in, out);
        return;
      }
      if (motion_reached(in)) {
        if (refine_left_ > 0) {
          // At the standoff the camera is three times closer than at step 4 and the arm almost
          // where the line needs it: re-measure the centre here, so the arm's model error
          // between the two postures cancels (the camera moves with the gripper).
          // The normal too: the rim's ellipse is larger here and less foreshortened. A normal far
          // from step 4's (the other branch of the planar ambiguity) is not averaged in.
          if (new_hand && valve_in_view(hand)) {
            refine_sum_ += hand.p_base;
            ++refine_count_;
            --refine_left_;
            // And the LEDs' angle, the one step 6c compares with from this same place after the
            // turn: step 4's roll, seen from afar and aslant, can be 15-20 deg off (seed 1083).
            refine_led_sum_ +=
                std::remainder(wheel_angle(hand.led_base) - wheel_angle(estimate_.led_base), kLedPeriodRad);
            ++refine_led_count_;
            const Eigen::Vector3d n = hand.n_base.normalized();
            if (n.dot(estimate_.n_base.normalized()) >= std::cos(kRefineNormalGate)) {
              refine_normal_sum_ += n;
              ++refine_normal_count_;
            }
          }
          if (refine_left_ == 0 && refine_count_ > 0) {
            estimate_.p_base = refine_sum_ / refine_count_;
            Eigen::Matrix3d r = pre_approach_.linear();
            if (2 * refine_normal_count_ > refine_count_) {
              // Tilt the grip with the normal (the smallest rotation): the fingers keep their
              // place between the spokes.
              const Eigen::Vector3d n_new = refine_normal_sum_.normalized();
              r = Eigen::Quaterniond::FromTwoVectors(estimate_.n_base.normalized(), n_new)
                      .toRotationMatrix() *
                  r;
              estimate_.n_base = n_new;
            }
            pre_approach_ = alignment_pose(estimate_, params_.approach_standoff_m, r);
            inserted_ = insertion_pose(estimate_, params_.insertion_depth_m - params_.approach_margin_m, r);
            request_alignment(true);
          }
          return;
        }
        if (!room_checked_) {
          // The plan judged the turn's room on its IK posture; the servo, free in the arm's
          // redundancy, may hold the pose with the last joint elsewhere. Judge it where it is and
          // take another symmetric grip, by the last joint alone, if the turn would reach a stop.
          room_checked_ = true;
          const ArmState& a = in.arms[idx(side_)];
          const Grip g = gripper_rotation(estimate_, params_.spoke_count, params_.led_spoke_offset_rad,
                                          a.gripper.linear(), wrist_room(a, side_));
          if (g.has_room && std::abs(g.roll_rad) > kRegripMinRoll) {
            pre_approach_.linear() = g.rotation;
            inserted_.linear() = g.rotation;
            wrist_first_ = true;
            wrist_roll_ = g.roll_rad;
            request(ArmMode::kTurn, ToolFrame::kGripper, pre_approach_, params_.turn_speed_rad_s, wrist_roll_,
                    true);
            return;
          }
        }
        go(State::kApproach, Reason::kAligned, in, out);
        turn_ref_angle_ = wheel_angle(estimate_.led_base) +
                          (refine_led_count_ > 0 ? refine_led_sum_ / refine_led_count_ : 0.0);
        inside_wheel_ = true;
        approach_shift_.setZero();
        request(ArmMode::kLine, ToolFrame::kGripper, inserted_, params_.approach_speed_m_s, 0.0, true);
      }
      return;

    case State::kApproach: {
      if (new_hand && valve_in_view(hand)) {
        // Visual servo on the line (step 6a): the centre seen now, relative to the camera that
        // moves with the gripper, corrects the end sideways; the depth stays the step-5 one.
        const Eigen::Vector3d n = estimate_.n_base.normalized();
        Eigen::Vector3d lateral = hand.p_base - estimate_.p_base;
        lateral -= lateral.dot(n) * n;
        approach_shift_ += params_.approach_servo_gain * (lateral - approach_shift_);
        const double norm = approach_shift_.norm();
        if (norm > params_.approach_servo_max_m) approach_shift_ *= params_.approach_servo_max_m / norm;
      }
      kinematics::Pose end = inserted_;
      end.translation() += approach_shift_;
      request(ArmMode::kLine, ToolFrame::kGripper, end, params_.approach_speed_m_s, 0.0, false);
      // Close up the LEDs may leave the view or blur: "switched off" is judged before the line only.
      if (motion_unreachable(in) && grips_tried_ + 1 < params_.spoke_count) {
        // The line ran into a limit: back out along it and align with the next grip, which asks
        // another posture of the arm.
        regrip_ = true;
        go(State::kRetract, Reason::kUnreachable, in, out);
        request(ArmMode::kLine, ToolFrame::kGripper, pre_approach_, params_.approach_speed_m_s, 0.0, true);
        return;
      }
      if (motion_unreachable(in) && !tried_other_arm_) {
        // Every grip of this arm ran its line into a limit (an arm that passed step 3's reach
        // check with little room, schedule seed 13): back out along the line, then the other arm.
        swap_after_retract_ = true;
        go(State::kRetract, Reason::kUnreachable, in, out);
        request(ArmMode::kLine, ToolFrame::kGripper, pre_approach_, params_.approach_speed_m_s, 0.0, true);
        return;
      }
      if (motion_unreachable(in)) {
        abort_job(Reason::kUnreachable, true, in, out);
        return;
      }
      if (motion_reached(in)) {
        go(State::kTurn, Reason::kInserted, in, out);
        turn_tracking_ = false;
        wheel_turned_ = 0.0;
        turn_extra_rad_ = 0.0;
        // Clockwise as seen from the robot facing the wheel is a positive turn about the gripper
        // axis, which points into the wheel.
        const double sign = job_.direction == Direction::kClockwise ? 1.0 : -1.0;
        inserted_ = end;  // where the fingers are: the turn and the retreat start from here
        request(ArmMode::kTurn, ToolFrame::kGripper, inserted_, params_.turn_speed_rad_s,
                sign * (turn_goal_rad_ + turn_play_now_rad_), true);
      }
      return;
    }

    case State::kTurn: {
      // The LEDs turn with the wheel and the camera with the gripper: the LED pattern's angle
      // about the wheel axis, in the base frame, is the wheel's own angle. Watch it, stop when the
      // wheel (not the gripper) has turned as asked, and turn on a little if the fingers slipped.
      const double sign = job_.direction == Direction::kClockwise ? -1.0 : 1.0;  // about n
      if (new_hand && valve_in_view(hand)) {
        const double a = wheel_angle(hand.led_base);
        if (turn_tracking_) wheel_turned_ += std::remainder(a - turn_last_angle_, kLedPeriodRad);
        turn_tracking_ = true;
        turn_last_angle_ = a;
        turn_last_seen_t_ = in.t;
      }
      const bool watching = turn_tracking_ && in.t - turn_last_seen_t_ < 0.3;
      const double turned = sign * wheel_turned_;
      // Stopping early on what the LEDs say would trust one noisy view of a wheel half hidden by
      // the fingers; turning on after the planned turn, when they say it fell short, does not.
      const bool done = watching && turned >= turn_goal_rad_ + params_.turn_tolerance_rad;
      if (!done && motion_reached(in)) {
        const double remaining = turn_goal_rad_ - turned;
        if (watching && remaining > params_.turn_tolerance_rad &&
            turn_extra_rad_ + remaining <= params_.max_turn_extra_rad) {
          turn_extra_rad_ += remaining;
          request(ArmMode::kTurn, ToolFrame::kGripper, inserted_, params_.turn_speed_rad_s, -sign * remaining,
                  true);
          return;
        }
      }
      if (done || motion_reached(in)) {
        job_turned_ = true;
        go(State::kRetract, Reason::kTurned, in, out);
        request(ArmMode::kLine, ToolFrame::kGripper, pre_approach_, params_.approach_speed_m_s, 0.0, true);
      }
      return;
    }

    case State::kRetract:
      request(ArmMode::kLine, ToolFrame::kGripper, pre_approach_, params_.approach_speed_m_s, 0.0, false);
      if (swap_after_retract_ && (motion_reached(in) || motion_unreachable(in))) {
        swap_after_retract_ = false;
        if (motion_unreachable(in)) {  // stuck in the wheel: nothing turned, the job fails
          abort_job(Reason::kUnreachable, true, in, out);
          return;
        }
        inside_wheel_ = false;
        try_other_arm(in, out);
        return;
      }
      if (regrip_ && motion_reached(in)) {
        regrip_ = false;
        inside_wheel_ = false;
        next_grip();
        go(State::kAlignment, Reason::kUnreachable, in, out);
        request_alignment(true);
        return;
      }
      if (regrip_ && motion_unreachable(in)) {
        regrip_ = false;  // nothing turned: the job fails, it is not done
        abort_job(Reason::kUnreachable, false, in, out);
        return;
      }
      if (motion_reached(in) || motion_unreachable(in)) {
        inside_wheel_ = false;
        if (motion_reached(in) && verify_turn(in, new_hand, hand, out)) return;
        go(State::kReturn, Reason::kRetracted, in, out);
        request_return(in, true);
      }
      return;

    case State::kReturn:
      if (!request_return(in, false)) return;
      // The valve is turned: a looking pose the arm cannot reach (step 2 may have found the
      // LEDs before getting there) ends the job where the arm stands, clear of the wheel.
      if (motion_reached(in) || motion_unreachable(in)) {
        finish_job(true, Reason::kJobDone, out);
        go(State::kWait, Reason::kReturned, in, out);
        hold();
      }
      return;

    case State::kWait:
      hold();
      if (!queue_.empty() && new_hand && valve_in_view(hand)) {
        // A valve lit on the panel the camera watches: straight to Arm Search (sec. 4).
        start_next_job(in, out, State::kArmSearch);
        request(ArmMode::kPose, ToolFrame::kCamera, looking_, 0.0, 0.0, true);
        return;
      }
      if (in_state(in) > params_.t_wait_s) {
        if (!queue_.empty()) {
          start_next_job(in, out, State::kHeadSearch);
        } else {
          go(State::kIdle, Reason::kNoMoreJobs, in, out);
        }
      }
      return;

    case State::kPark: {
      const bool parked = request_park(in, false);
      if (park_phase_ == 3 && motion_unreachable(in)) {
        // Not out of the way: the working arm must not start. Nothing was turned; the parked arm
        // holds where it stalled.
        finish_job(false, Reason::kUnreachable, out);
        hold();
        go(State::kIdle, Reason::kUnreachable, in, out);
        return;
      }
      if (!parked) return;
      parked_[idx(side_)] = true;
      worked_across_[idx(side_)] = false;
      start_arm_search(in, out, park_next_side_, Reason::kArmParked, park_then_joint_space_);
      return;
    }

    case State::kPaused:
    case State::kFault:
      hold();
      return;

    case State::kAborting:
      if (abort_phase_ == 0) {
        // Inside or near the wheel: leave along the approach line first.
        request(ArmMode::kLine, ToolFrame::kGripper, pre_approach_, params_.approach_speed_m_s, 0.0, false);
        if (motion_reached(in) || motion_unreachable(in)) {
          inside_wheel_ = false;
          abort_phase_ = 1;
          request_return(in, true);
        }
        return;
      }
      if (!request_return(in, false)) return;
      if (motion_reached(in) || motion_unreachable(in)) {
        // A make-up turn's wheel switched off: the operator took the first turn as done.
        finish_job(turn_made_up_ && abort_reason_ == Reason::kValveSwitchedOff, abort_reason_, out);
        if (!queue_.empty()) {
          start_next_job(in, out, State::kHeadSearch);
        } else {
          go(State::kIdle, Reason::kAborted, in, out);
          hold();
        }
      }
      return;
  }
}

}  // namespace fsm
