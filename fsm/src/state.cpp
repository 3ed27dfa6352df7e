#include "fsm/state.hpp"

namespace fsm {

const char* to_string(State s) noexcept {
  switch (s) {
    case State::kIdle:
      return "idle";
    case State::kHeadSearch:
      return "head_search";
    case State::kArmSearch:
      return "arm_search";
    case State::kZoom:
      return "zoom_centralization";
    case State::kPoseEstimation:
      return "pose_estimation";
    case State::kAlignment:
      return "alignment_corrections";
    case State::kApproach:
      return "approach";
    case State::kTurn:
      return "turn";
    case State::kRetract:
      return "retract";
    case State::kReturn:
      return "return";
    case State::kWait:
      return "wait";
    case State::kPaused:
      return "paused";
    case State::kAborting:
      return "aborting";
    case State::kFault:
      return "fault";
    case State::kPark:
      return "park";
  }
  return "unknown";
}

const char* to_string(Reason r) noexcept {
  switch (r) {
    case Reason::kNone:
      return "none";
    case Reason::kStart:
      return "start";
    case Reason::kNewJob:
      return "new_job";
    case Reason::kValveFoundInRoi:
      return "valve_found_in_roi";
    case Reason::kMultipleLitValves:
      return "multiple_lit_valves";
    case Reason::kLookingPoseReached:
      return "looking_pose_reached";
    case Reason::kLedsFound:
      return "leds_found";
    case Reason::kLedsLost:
      return "leds_lost";
    case Reason::kCentred:
      return "centred";
    case Reason::kEstimateReady:
      return "estimate_ready";
    case Reason::kEstimateRejected:
      return "estimate_rejected";
    case Reason::kAligned:
      return "aligned";
    case Reason::kInserted:
      return "inserted";
    case Reason::kTurned:
      return "turned";
    case Reason::kRetracted:
      return "retracted";
    case Reason::kReturned:
      return "returned";
    case Reason::kWaitOver:
      return "wait_over";
    case Reason::kValveOnSamePanel:
      return "valve_on_same_panel";
    case Reason::kUnreachable:
      return "unreachable";
    case Reason::kNoArmCanReach:
      return "no_arm_can_reach";
    case Reason::kValveSwitchedOff:
      return "valve_switched_off";
    case Reason::kStepTimeout:
      return "step_timeout";
    case Reason::kStaleMeasurement:
      return "stale_measurement";
    case Reason::kPauseCommand:
      return "pause_command";
    case Reason::kResumeCommand:
      return "resume_command";
    case Reason::kAbortCommand:
      return "abort_command";
    case Reason::kStopCommand:
      return "stop_command";
    case Reason::kAborted:
      return "aborted";
    case Reason::kFault:
      return "fault";
    case Reason::kFaultCleared:
      return "fault_cleared";
    case Reason::kJobDone:
      return "job_done";
    case Reason::kZoomLimited:
      return "zoom_limited";
    case Reason::kArmParked:
      return "arm_parked";
    case Reason::kTurnShort:
      return "turn_short";
    case Reason::kNoMoreJobs:
      return "no_more_jobs";
  }
  return "unknown";
}

int paper_step(State s) noexcept {
  switch (s) {
    case State::kHeadSearch:
      return 1;
    case State::kArmSearch:
      return 2;
    case State::kZoom:
      return 3;
    case State::kPoseEstimation:
      return 4;
    case State::kAlignment:
      return 5;
    case State::kApproach:
    case State::kTurn:
    case State::kRetract:
    case State::kReturn:
      return 6;
    default:
      return 0;
  }
}

}  // namespace fsm
