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
  kLedsLost,  ///< occlusion longer than the timeout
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
  kUnreachable,  ///< the arm cannot reach the pose: the other arm is tried
  kNoArmCanReach,
  kValveSwitchedOff,
  kStepTimeout,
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
  kZoomLimited,  ///< step 3 stopped short of d by the arm's reach; the view is close enough
  kArmParked,    ///< the other arm is out of the way: the working arm may start
  kTurnShort,    ///< step 6c: seen from the standoff, the wheel fell short; the rest is made up
};

const char* to_string(State s) noexcept;
const char* to_string(Reason r) noexcept;

/// Which of the paper's six steps (Fig. 6) a state belongs to; 0 for states outside them.
int paper_step(State s) noexcept;

}  // namespace fsm
