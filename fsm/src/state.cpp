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
    case Reason::kNotFound:
      return "not_found";
    case Reason::kNothingSeenAtLookingPose:
      return "nothing_seen_at_looking_pose";
    case Reason::kSearchAttemptsExhausted:
      return "search_attempts_exhausted";
    case Reason::kLedsLostInZoom:
      return "leds_lost_in_zoom";
    case Reason::kLedsLostInEstimation:
      return "leds_lost_in_estimation";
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
    case Reason::kLookingPoseUnreachable:
      return "looking_pose_unreachable";
    case Reason::kOtherArmRoomier:
      return "other_arm_roomier";
    case Reason::kZoomUnreachable:
      return "zoom_unreachable";
    case Reason::kNoGripReachable:
      return "no_grip_reachable";
    case Reason::kLastGripBlocked:
      return "last_grip_blocked";
    case Reason::kLineBlocked:
      return "line_blocked";
    case Reason::kNextGrip:
      return "next_grip";
    case Reason::kNoArmCanInsert:
      return "no_arm_can_insert";
    case Reason::kRetractBlocked:
      return "retract_blocked";
    case Reason::kParkUnreachable:
      return "park_unreachable";
    case Reason::kNoArmReachesLookingPose:
      return "no_arm_reaches_looking_pose";
    case Reason::kNoArmReachesZoomPose:
      return "no_arm_reaches_zoom_pose";
    case Reason::kNoArmReachesGrip:
      return "no_arm_reaches_grip";
    case Reason::kValveSwitchedOff:
      return "valve_switched_off";
    case Reason::kArmSearchTimeout:
      return "arm_search_timeout";
    case Reason::kZoomTimeout:
      return "zoom_timeout";
    case Reason::kEstimationTimeout:
      return "estimation_timeout";
    case Reason::kAlignmentTimeout:
      return "alignment_timeout";
    case Reason::kApproachTimeout:
      return "approach_timeout";
    case Reason::kTurnTimeout:
      return "turn_timeout";
    case Reason::kRetractTimeout:
      return "retract_timeout";
    case Reason::kReturnTimeout:
      return "return_timeout";
    case Reason::kParkTimeout:
      return "park_timeout";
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
    case Reason::kZoomSettledOffCentre:
      return "zoom_settled_off_centre";
    case Reason::kSeenNearEnough:
      return "seen_near_enough";
    case Reason::kArmParked:
      return "arm_parked";
    case Reason::kTurnShort:
      return "turn_short";
    case Reason::kNoMoreJobs:
      return "no_more_jobs";
  }
  return "unknown";
}

const char* to_string(Phase p) noexcept {
  switch (p) {
    case Phase::kNone:
      return "none";
    case Phase::kArmSearchRetreat:
      return "arm_search/retreat";
    case Phase::kArmSearchLooking:
      return "arm_search/looking";
    case Phase::kArmSearchBeside:
      return "arm_search/beside";
    case Phase::kZoomVia:
      return "zoom_centralization/via";
    case Phase::kZoomIn:
      return "zoom_centralization/in";
    case Phase::kAlignmentWristTurn:
      return "alignment_corrections/wrist_turn";
    case Phase::kAlignmentPose:
      return "alignment_corrections/pose";
    case Phase::kRetractOut:
      return "retract/out";
    case Phase::kRetractForNextGrip:
      return "retract/for_next_grip";
    case Phase::kRetractForOtherArm:
      return "retract/for_other_arm";
    case Phase::kRetractVerify:
      return "retract/verify";
    case Phase::kReturnBackOff:
      return "return/back_off";
    case Phase::kReturnJointWayBack:
      return "return/joint_way_back";
    case Phase::kReturnServoWayBack:
      return "return/servo_way_back";
    case Phase::kReturnOutAlongView:
      return "return/out_along_view";
    case Phase::kReturnLookingPlanned:
      return "return/looking_planned";
    case Phase::kReturnLookingServo:
      return "return/looking_servo";
    case Phase::kAbortingAlongLine:
      return "aborting/along_line";
    case Phase::kAbortingBackOff:
      return "aborting/back_off";
    case Phase::kAbortingJointWayBack:
      return "aborting/joint_way_back";
    case Phase::kAbortingServoWayBack:
      return "aborting/servo_way_back";
    case Phase::kAbortingOutAlongView:
      return "aborting/out_along_view";
    case Phase::kAbortingLookingPlanned:
      return "aborting/looking_planned";
    case Phase::kAbortingLookingServo:
      return "aborting/looking_servo";
    case Phase::kParkBackOut:
      return "park/back_out";
    case Phase::kParkJointWayBack:
      return "park/joint_way_back";
    case Phase::kParkFold:
      return "park/fold";
    case Phase::kParkToPosture:
      return "park/to_posture";
  }
  return "unknown";
}

const char* status_name(State s, Phase p) noexcept {
  return p == Phase::kNone ? to_string(s) : to_string(p);
}

bool swaps_arm(Reason r) noexcept {
  switch (r) {
    case Reason::kLookingPoseUnreachable:
    case Reason::kOtherArmRoomier:
    case Reason::kZoomUnreachable:
    case Reason::kNoGripReachable:
    case Reason::kLastGripBlocked:
      return true;
    default:
      return false;
  }
}

Reason no_arm_left(Reason why_swapped) noexcept {
  switch (why_swapped) {
    case Reason::kLookingPoseUnreachable:
      return Reason::kNoArmReachesLookingPose;
    case Reason::kOtherArmRoomier:
    case Reason::kZoomUnreachable:
      return Reason::kNoArmReachesZoomPose;
    case Reason::kLastGripBlocked:
      return Reason::kNoArmCanInsert;
    default:
      return Reason::kNoArmReachesGrip;
  }
}

bool is_no_arm_left(Reason r) noexcept {
  switch (r) {
    case Reason::kNoArmReachesLookingPose:
    case Reason::kNoArmReachesZoomPose:
    case Reason::kNoArmReachesGrip:
    case Reason::kNoArmCanInsert:
      return true;
    default:
      return false;
  }
}

Reason step_timeout(State s) noexcept {
  switch (s) {
    case State::kArmSearch:
      return Reason::kArmSearchTimeout;
    case State::kZoom:
      return Reason::kZoomTimeout;
    case State::kPoseEstimation:
      return Reason::kEstimationTimeout;
    case State::kAlignment:
      return Reason::kAlignmentTimeout;
    case State::kApproach:
      return Reason::kApproachTimeout;
    case State::kTurn:
      return Reason::kTurnTimeout;
    case State::kRetract:
      return Reason::kRetractTimeout;
    case State::kReturn:
      return Reason::kReturnTimeout;
    case State::kPark:
      return Reason::kParkTimeout;
    default:
      return Reason::kNone;
  }
}

bool is_step_timeout(Reason r) noexcept {
  switch (r) {
    case Reason::kArmSearchTimeout:
    case Reason::kZoomTimeout:
    case Reason::kEstimationTimeout:
    case Reason::kAlignmentTimeout:
    case Reason::kApproachTimeout:
    case Reason::kTurnTimeout:
    case Reason::kRetractTimeout:
    case Reason::kReturnTimeout:
    case Reason::kParkTimeout:
      return true;
    default:
      return false;
  }
}

bool is_reach_limit(Reason r) noexcept {
  switch (r) {
    case Reason::kLineBlocked:
    case Reason::kNextGrip:
    case Reason::kNoArmCanInsert:
    case Reason::kRetractBlocked:
    case Reason::kParkUnreachable:
      return true;
    default:
      return swaps_arm(r);
  }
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
