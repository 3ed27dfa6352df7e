#include "fsm/machine.hpp"

#include <algorithm>
#include <cmath>

#include "steps/step_context.hpp"

namespace fsm {

namespace {

// Re-issues what a pause or a stale-data hold interrupted, as a new motion: lines re-plan from
// where the arm is, a turn turns what is left of it (the whole of it again turns the wheel too far).
void reissue_held(detail::StepState& s, const Inputs& in) noexcept {
  s.arm = s.held_request;
  s.arm.id = s.next_request_id++;
  if (s.arm.mode != ArmMode::kTurn) return;
  const double q7 = in.arms[detail::idx(s.side)].q[kinematics::kArmJoints - 1];
  const double left = std::max(0.0, std::abs(s.arm.turn_rad) - std::abs(q7 - s.turn_from_q7));
  s.arm.turn_rad = std::copysign(left, s.arm.turn_rad);
  s.turn_from_q7 = q7;
}

}  // namespace

using detail::idx;
using detail::StepContext;
using detail::StepOutcome;

namespace {

bool job_valid(const Job& j, const MachineParams& p, const char** why) {
  const ValveCheck known = p.valves.check(j.valve);
  if (known != ValveCheck::kKnown) {
    *why = to_string(known);
    return false;
  }
  if (!std::isfinite(j.angle_rad) || j.angle_rad <= 0.0 || j.angle_rad > p.max_turn_rad) {
    *why = "turn angle out of range";
    return false;
  }
  return true;
}

StepOutcome run_step(State state, StepContext& c) noexcept {
  switch (state) {
    case State::kIdle:
      return detail::step_idle(c);
    case State::kHeadSearch:
      return detail::step_head_search(c);
    case State::kArmSearch:
      return detail::step_arm_search(c);
    case State::kZoom:
      return detail::step_zoom(c);
    case State::kPoseEstimation:
      return detail::step_pose_estimation(c);
    case State::kAlignment:
      return detail::step_alignment(c);
    case State::kApproach:
      return detail::step_approach(c);
    case State::kTurn:
      return detail::step_turn(c);
    case State::kRetract:
      return detail::step_retract(c);
    case State::kReturn:
      return detail::step_return(c);
    case State::kWait:
      return detail::step_wait(c);
    case State::kPark:
      return detail::step_park(c);
    case State::kAborting:
      return detail::step_abort(c);
    case State::kPaused:
    case State::kFault:
      break;
  }
  detail::hold(c.s);
  return detail::stay();
}

Phase return_phase(detail::ReturnPhase p, bool aborting) noexcept {
  using detail::ReturnPhase;
  switch (p) {
    case ReturnPhase::kBackOff:
      return aborting ? Phase::kAbortingBackOff : Phase::kReturnBackOff;
    case ReturnPhase::kJointWayBack:
      return aborting ? Phase::kAbortingJointWayBack : Phase::kReturnJointWayBack;
    case ReturnPhase::kServoWayBack:
      return aborting ? Phase::kAbortingServoWayBack : Phase::kReturnServoWayBack;
    case ReturnPhase::kOutAlongView:
      return aborting ? Phase::kAbortingOutAlongView : Phase::kReturnOutAlongView;
    case ReturnPhase::kLookingPlanned:
      return aborting ? Phase::kAbortingLookingPlanned : Phase::kReturnLookingPlanned;
    case ReturnPhase::kLookingServo:
      return aborting ? Phase::kAbortingLookingServo : Phase::kReturnLookingServo;
  }
  return Phase::kNone;
}

}  // namespace

Phase Machine::phase() const noexcept {
  using namespace detail;
  switch (state_) {
    case State::kArmSearch:
      if (s_.search.retreat == Retreat::kGoing) return Phase::kArmSearchRetreat;
      return s_.search.shift > 0 ? Phase::kArmSearchBeside : Phase::kArmSearchLooking;
    case State::kZoom:
      return s_.zoom.via_done ? Phase::kZoomIn : Phase::kZoomVia;
    case State::kAlignment:
      return s_.align.wrist_first ? Phase::kAlignmentWristTurn : Phase::kAlignmentPose;
    case State::kRetract:
      if (job_.verifying) return Phase::kRetractVerify;
      switch (job_.retract_for) {
        case RetractFor::kNextGrip:
          return Phase::kRetractForNextGrip;
        case RetractFor::kOtherArm:
          return Phase::kRetractForOtherArm;
        case RetractFor::kReturn:
          break;
      }
      return Phase::kRetractOut;
    case State::kReturn:
      return return_phase(s_.ret.phase, false);
    case State::kAborting:
      if (s_.abort.phase == AbortPhase::kAlongLine) return Phase::kAbortingAlongLine;
      return return_phase(s_.ret.phase, true);
    case State::kPark:
      switch (s_.park.phase) {
        case ParkPhase::kBackOut:
          return Phase::kParkBackOut;
        case ParkPhase::kJointWayBack:
          return Phase::kParkJointWayBack;
        case ParkPhase::kFold:
          return Phase::kParkFold;
        case ParkPhase::kToPosture:
          return Phase::kParkToPosture;
      }
      return Phase::kNone;
    default:
      return Phase::kNone;
  }
}

void Machine::go(State to, Reason why, const Inputs& in, Outputs& out) noexcept {
  out.transition = {true, state_, to, why, in.t};
  state_ = to;
  last_reason_ = why;
  if (to == State::kHeadSearch) s_.sweep = {};  // each entry sweeps its own two full sweeps
  if (to == State::kArmSearch) {
    // This arm leaves where it stood for a panel: no longer parked, across if not its own side's.
    s_.park.parked[idx(s_.side)] = false;
    s_.park.worked_across[idx(s_.side)] = detail::valve_side(s_) != s_.side;
  }
  entered_t_ = in.t;
  s_.reached_t = -1.0;
  s_.last_leds_t = in.t;
  s_.stale_hold = false;
}

void Machine::apply(const StepOutcome& o, const Inputs& in, Outputs& out) noexcept {
  if (o.finish_job) finish_job(o.success, o.job_reason, out);
  if (o.start_next_job) {
    start_next_job(o.next, in, out);
  } else if (o.transition) {
    go(o.next, o.why, in, out);
  }
}

void Machine::finish_job(bool success, Reason why, Outputs& out) noexcept {
  if (!job_active_) return;
  out.job_result = {true, job_.job, success, why};
  job_active_ = false;
}

void Machine::start_next_job(State first, const Inputs& in, Outputs& out) noexcept {
  job_ = {};
  job_.job = queue_.front();
  queue_.pop();
  job_active_ = true;
  job_.turn_goal_rad = job_.job.angle_rad;
  job_.turn_play_now_rad = params_.turn_play_rad;
  if (first == State::kArmSearch) detail::begin_arm_search(s_);
  go(first, first == State::kHeadSearch ? Reason::kNewJob : Reason::kValveOnSamePanel, in, out);
}

void Machine::handle_command(StepContext& c) noexcept {
  const Inputs& in = c.in;
  Outputs& out = c.out;
  const Command& cmd = in.command;
  if (cmd.kind == CommandKind::kNone) return;
  CommandAck& ack = out.ack;
  ack.happened = true;
  ack.command_id = cmd.id;
  ack.accepted = false;
  switch (cmd.kind) {
    case CommandKind::kTarget: {
      if (cmd.job_count <= 0 || cmd.job_count > Command::kMaxJobs) {
        ack.why = "a target needs 1 to 16 valves";
        return;
      }
      if (queue_.size() + cmd.job_count > JobQueue::kCapacity) {
        ack.why = "job queue full";
        return;
      }
      for (int i = 0; i < cmd.job_count; ++i) {
        if (!job_valid(cmd.jobs[i], params_, &ack.why)) return;
      }
      for (int i = 0; i < cmd.job_count; ++i) {
        Job j = cmd.jobs[i];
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
      s_.held_request = s_.arm;
      detail::hold(s_);
      ack.accepted = true;
      go(State::kPaused, Reason::kPauseCommand, in, out);
      return;
    case CommandKind::kResume:
      if (state_ == State::kPaused) {
        ack.accepted = true;
        if (resume_state_ == State::kArmSearch) detail::begin_arm_search(s_);
        go(resume_state_, Reason::kResumeCommand, in, out);
        reissue_held(s_, in);
        return;
      }
      if (state_ == State::kFault) {
        if (in.faults != 0) {
          ack.why = "fault still active";
          return;
        }
        ack.accepted = true;
        apply(detail::abort_job(c, Reason::kFault, job_.inside_wheel, Reason::kFaultCleared), in, out);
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
      apply(detail::abort_job(c, Reason::kAbortCommand, job_.inside_wheel), in, out);
      return;
    case CommandKind::kStop:
      ack.accepted = true;
      queue_.clear();
      finish_job(false, Reason::kStopCommand, out);
      detail::hold(s_);
      out.head = {};
      go(State::kIdle, Reason::kStopCommand, in, out);
      return;
    case CommandKind::kNone:
      return;
  }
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
  out.arm = s_.arm;
}

void Machine::step_states(const Inputs& in, Outputs& out) noexcept {
  StepContext c{params_, in, out, s_, job_};
  if (in.faults != 0 && state_ != State::kFault) {
    resume_state_ = state_;
    detail::hold(s_);
    go(State::kFault, Reason::kFault, in, out);
  }
  handle_command(c);

  HandView& hand = c.hand;
  hand = in.hands[idx(s_.side)];
  const bool new_hand = hand.fresh && hand.seq != s_.last_hand_seq;
  if (new_hand && detail::valve_in_view(hand) &&
      (state_ == State::kArmSearch || state_ == State::kZoom || state_ == State::kPoseEstimation)) {
    // Steps 2-4 see the wheel from changing viewpoints: they settle the planar ambiguity.
    job_.normal_vote.add(hand.n_base, hand.n_mirror_base);
  }
  if (detail::valve_in_view(hand)) hand.n_base = job_.normal_vote.choose(hand.n_base, hand.n_mirror_base);
  if (hand.fresh) s_.last_hand_seq = hand.seq;
  if (detail::valve_in_view(hand)) s_.last_leds_t = in.t;

  // Steps that move on vision hold the arm while the active camera's data is stale.
  const bool vision_guided = state_ == State::kArmSearch || state_ == State::kZoom ||
                             state_ == State::kPoseEstimation || state_ == State::kAlignment ||
                             state_ == State::kApproach;
  if (vision_guided && !hand.fresh) {
    if (!s_.stale_hold) {
      out.notice = Reason::kStaleMeasurement;
      s_.held_request = s_.arm;
    }
    s_.stale_hold = true;
    detail::hold(s_);
    return;
  }
  if (s_.stale_hold) {
    s_.stale_hold = false;
    reissue_held(s_, in);
  }

  const bool timed = state_ != State::kIdle && state_ != State::kHeadSearch && state_ != State::kWait &&
                     state_ != State::kPaused && state_ != State::kFault && state_ != State::kAborting;
  if (timed && in.t - entered_t_ > params_.step_timeout_s) {
    apply(detail::abort_job(c, step_timeout(state_), job_.inside_wheel), in, out);
  }

  c.state = state_;
  c.new_hand = new_hand;
  c.in_state = in.t - entered_t_;
  c.jobs_waiting = !queue_.empty();
  apply(run_step(state_, c), in, out);
}

}  // namespace fsm
