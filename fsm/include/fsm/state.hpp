#pragma once
/// The states of the operating procedure (sec. 4, Fig. 6) and the named reasons of every
/// transition. Both print as words (to_string) in status, events and logs.

#include <cstdint>

namespace fsm {

enum class State : std::uint8_t {
  kIdle = 0,        ///< no job: arms and head hold
  kHeadSearch,      ///< step 1: sweep the head camera for a lit valve
  kArmSearch,       ///< step 2: the chosen arm to the looking position p_l; the hand camera looks
  kZoom,            ///< step 3: Zoom & Centralization at distance d
  kPoseEstimation,  ///< step 4: collect and filter estimates
  kAlignment,       ///< step 5: Alignment & Corrections, eqs. (4)-(6)
  kApproach,        ///< step 6a: straight line into the wheel
  kTurn,            ///< step 6b: rotate the last joint
  kRetract,         ///< step 6c: back along the same line
  kReturn,          ///< step 6d: back to the looking position
  kWait,            ///< T_wait watching the same panel
  kPaused,          ///< operator pause: everything holds
  kAborting,        ///< retract along the approach line (if inside), then return
  kFault,           ///< a fault holds the arms until it clears and the operator resumes
  kPark,            ///< the other arm to its park posture first, out of the way of the one to work
};
inline constexpr int kStateCount = 15;

enum class Reason : std::uint8_t {
  kNone = 0,
  kStart,
  kNewJob,
  kValveFoundInRoi,
  kMultipleLitValves,  ///< assumption A1 broken: refuse to guess
  kLookingPoseReached,
  kLedsFound,
  kNotFound,  ///< step 1: not_found_sweeps full sweeps of the pan range, no lit valve in R: the job fails
  kNothingSeenAtLookingPose,  ///< step 2: the looking pose and the poses beside it saw nothing: step 1 again
  kSearchAttemptsExhausted,   ///< ... max_search_attempts times: the job fails
  kLedsLostInZoom,            ///< step 3: the LEDs out of view longer than the occlusion timeout
  kLedsLostInEstimation,      ///< step 4: the same while the samples are collected
  kCentred,
  kEstimateReady,
  kEstimateRejected,  ///< the filter kept too few samples
  kAligned,
  kInserted,
  kTurned,
  kRetracted,
  kReturned,
  kWaitOver,
  kValveOnSamePanel,
  // An arm that cannot make a step gives the valve to the other (try_other_arm) for one of:
  kLookingPoseUnreachable,  ///< step 2: the looking pose stalled, in joint space too
  kOtherArmRoomier,         ///< step 3: the reach check found the other arm has the room this one lacks
  kZoomUnreachable,         ///< step 3: the zoom pose stalled, planned too, too far to estimate from
  kNoGripReachable,         ///< step 5: no symmetric grip's alignment pose can be reached
  kLastGripBlocked,         ///< step 6a: the line of this arm's last grip ran into a limit
  // The other arm was tried already: the job fails, named by what it failed at.
  kNoArmReachesLookingPose,  ///< step 2
  kNoArmReachesZoomPose,     ///< step 3
  kNoArmReachesGrip,         ///< step 5
  kLineBlocked,              ///< step 6a: the line ran into a limit; out again for the next grip
  kNextGrip,                 ///< step 6c: back out of a blocked line, aligning with the next grip
  kNoArmCanInsert,           ///< step 6a: the last grip's line blocked and the other arm tried already
  kRetractBlocked,           ///< step 6c: the retract out of a blocked line stalled
  kParkUnreachable,          ///< the arm in the way stalled short of its park posture
  kValveSwitchedOff,
  // A step took longer than step_timeout_s: the job fails, named by the step.
  kArmSearchTimeout,
  kZoomTimeout,
  kEstimationTimeout,
  kAlignmentTimeout,
  kApproachTimeout,
  kTurnTimeout,
  kRetractTimeout,
  kReturnTimeout,
  kParkTimeout,
  kStaleMeasurement,
  kPauseCommand,
  kResumeCommand,
  kAbortCommand,
  kStopCommand,
  kAborted,
  kFault,
  kFaultCleared,
  kJobDone,
  kNoMoreJobs,
  kZoomLimited,           ///< step 3 stopped short of d by the arm's reach; the view is close enough
  kZoomSettledOffCentre,  ///< step 3 converged short of centring for good; the view is close enough
  kSeenNearEnough,        ///< step 2 after a lost zoom: the wheel is near enough to estimate from here
  kArmParked,             ///< the other arm is out of the way: the working arm may start
  kTurnShort,             ///< step 6c: seen from the standoff, the wheel fell short; the rest is made up
};
inline constexpr int kReasonCount = static_cast<int>(Reason::kTurnShort) + 1;

/// Where a state is within its own procedure, for states that have one (kNone for the others).
/// Each prints as "state/phase".
enum class Phase : std::uint8_t {
  kNone = 0,
  kArmSearchRetreat,      ///< from afar: straight in to the looking radius, the orientation kept
  kArmSearchLooking,      ///< to the looking pose and looking from there
  kArmSearchBeside,       ///< looking again from a pose beside the looking pose
  kZoomVia,               ///< to d + zoom_via_m on the view axis
  kZoomIn,                ///< straight in to d along it, centring
  kAlignmentWristTurn,    ///< the last joint alone turns to the grip
  kAlignmentPose,         ///< to the standoff pose, then measuring there
  kRetractOut,            ///< back along the line after the turn
  kRetractForNextGrip,    ///< back out of a blocked line, for the next grip
  kRetractForOtherArm,    ///< back out of the last grip's blocked line, for the other arm
  kRetractVerify,         ///< step 6c: at the standoff, looking at how far the wheel went
  kReturnBackOff,         ///< along the wheel's axis, clear of it
  kReturnJointWayBack,    ///< joint space to the posture step 5 began from
  kReturnServoWayBack,    ///< the servo there, when the joint path was refused
  kReturnOutAlongView,    ///< out along the camera's view axis, the way step 3 came in
  kReturnLookingPlanned,  ///< the looking pose, planned
  kReturnLookingServo,    ///< the looking pose by the servo's own way
  kAbortingAlongLine,     ///< out of the wheel along the approach line
  kAbortingBackOff,       ///< then as the return: kReturnBackOff ...
  kAbortingJointWayBack,
  kAbortingServoWayBack,
  kAbortingOutAlongView,
  kAbortingLookingPlanned,
  kAbortingLookingServo,
  kParkBackOut,       ///< the gripper backs out along its axis
  kParkJointWayBack,  ///< joint space to the posture step 5 began from
  kParkFold,          ///< shoulder and elbow folded where the arm stands
  kParkToPosture,     ///< joint space to the park posture
};
inline constexpr int kPhaseCount = static_cast<int>(Phase::kParkToPosture) + 1;

const char* to_string(State s) noexcept;
const char* to_string(Reason r) noexcept;
/// "state/phase", e.g. "return/joint_way_back"; "none" for kNone.
const char* to_string(Phase p) noexcept;
/// The state as status shows it: "state/phase" where the state has a phase, else "state".
const char* status_name(State s, Phase p) noexcept;

/// The reasons the old `unreachable` covered: the arm could not make a pose, a grip, a line or a
/// retreat (for logs and diagnostics that single them out).
bool is_reach_limit(Reason r) noexcept;
/// The reasons an arm gives the valve to the other arm for.
bool swaps_arm(Reason r) noexcept;
/// The job's failure once the other arm was tried already, for the reason this arm gave it up.
Reason no_arm_left(Reason why_swapped) noexcept;
/// The reasons a job fails for once both arms were tried (no_arm_left's).
bool is_no_arm_left(Reason r) noexcept;
/// The step timeout's reason in state s (kNone for the states without a timeout).
Reason step_timeout(State s) noexcept;
bool is_step_timeout(Reason r) noexcept;

/// Which of the paper's six steps (Fig. 6) a state belongs to; 0 for states outside them.
int paper_step(State s) noexcept;

}  // namespace fsm
