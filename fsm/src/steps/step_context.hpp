#pragma once
/// Private to fsm/src: the context fsm::Machine's steps run in, their outcome, and the helpers
/// they share. A step reads the tick's inputs, writes the arm request, head and reach query,
/// and returns what should happen next; only Machine::step applies a transition.

#include <cmath>
#include <optional>

#include "fsm/alignment.hpp"
#include "fsm/detail/step_state.hpp"
#include "fsm/inputs.hpp"
#include "fsm/outputs.hpp"
#include "fsm/params.hpp"
#include "fsm/state.hpp"

namespace fsm::detail {

using kinematics::Pose;
using kinematics::Side;
using kinematics::ToolFrame;

constexpr int idx(Side s) {
  return static_cast<int>(s);
}
constexpr Side other(Side s) {
  return s == Side::kLeft ? Side::kRight : Side::kLeft;
}
// Symmetric grips lie a spoke gap apart; a roll below this is the grip held, not another.
inline constexpr double kRegripMinRoll = 0.2;
// A standoff normal this far from step 4's is the planar ambiguity's other branch (about 15 deg
// away at the standoff), not a better look; step 4's filtered normals are within ~5 deg.
inline constexpr double kRefineNormalGate = 0.15;
// A wheel centre seen this near the estimate's is that wheel: two wheels stand at least a
// diameter (0.11 m) apart, and step 4's estimate is within about 13 mm [m].
inline constexpr double kSameWheelM = 0.03;
// The four LEDs look alike every quarter turn [rad].
inline constexpr double kLedPeriodRad = M_PI / 2.0;
// An arm whose joints are all this near a posture stands at it [rad].
inline constexpr double kAtPostureRad = 0.02;
// A park's back-off that makes no progress this long has gone as far as the arm goes.
inline constexpr double kBackoffStallS = 0.5;
// A zoom converged this long without centring the wheel has gone as far as the arm goes [s]
// (centring takes well under a second once converged).
inline constexpr double kCentringSettleS = 3.0;
// Step 2's poses beside the looking pose.
inline constexpr int kSearchShifts = 4;

/// What a step asks of Machine::step: stay, or a transition; before it, perhaps the end of the
/// job, and with it perhaps the start of the next (whose reason follows from its first state).
struct [[nodiscard]] StepOutcome {
  bool transition = false;
  State next = State::kIdle;
  Reason why = Reason::kNone;
  bool finish_job = false;
  bool success = false;
  Reason job_reason = Reason::kNone;
  bool start_next_job = false;
};

[[nodiscard]] inline StepOutcome stay() noexcept {
  return {};
}
[[nodiscard]] inline StepOutcome go_to(State next, Reason why) noexcept {
  StepOutcome o;
  o.transition = true;
  o.next = next;
  o.why = why;
  return o;
}
[[nodiscard]] inline StepOutcome next_job(State first) noexcept {
  StepOutcome o;
  o.transition = true;
  o.next = first;
  o.start_next_job = true;
  return o;
}
/// The job ends (if one is active) before `then`.
[[nodiscard]] inline StepOutcome finish_job(bool success, Reason why, StepOutcome then) noexcept {
  then.finish_job = true;
  then.success = success;
  then.job_reason = why;
  return then;
}

/// One tick of a step: the machine's parameters, the inputs and outputs, the shared state and
/// the job's, and what Machine::step found before stepping.
struct StepContext {
  const MachineParams& p;
  const Inputs& in;
  Outputs& out;
  StepState& s;
  JobContext& job;
  State state = State::kIdle;  ///< the state stepped
  HandView hand{};             ///< the active camera's view, its normal chosen by the vote
  bool new_hand = false;       ///< ... and a view not seen before
  double in_state = 0.0;       ///< since the state was entered [s]
  bool jobs_waiting = false;   ///< the queue holds a job
};

inline bool valve_in_view(const HandView& v) noexcept {
  return v.fresh && v.lit_sets == 1 && v.has_pose;
}
/// The side of the robot the valve at theta is on (its arm's own side).
inline Side valve_side(const StepState& s) noexcept {
  return s.theta >= 0.0 ? Side::kLeft : Side::kRight;
}

void request(StepContext& c, ArmMode mode, ToolFrame frame, const Pose& target, double speed, double turn_rad,
             bool new_motion) noexcept;
void hold(StepState& s) noexcept;
bool motion_reached(const StepContext& c) noexcept;
bool motion_unreachable(const StepContext& c) noexcept;
/// Arm Search's entry: the search starts over from the looking pose itself.
void begin_arm_search(StepState& s) noexcept;

/// Step 5's pose, whose straight line into the wheel must also stay inside the limits (step 6a).
void request_alignment(StepContext& c, bool new_motion) noexcept;
/// The last joint's whole turn for the job: angle, play and slip allowance (signed, cw > 0).
double whole_turn_rad(const StepContext& c) noexcept;
/// Turns the alignment to the wheel's next symmetric grip; false when all have been tried.
bool next_grip(StepContext& c) noexcept;
/// Step 3's camera pose for the current leg: at d + zoom_via_m, then at d.
Pose zoom_target(const StepContext& c) noexcept;
/// What `side`'s last joint has, and needs, for that turn.
WristRoom wrist_room(const StepContext& c, const ArmState& arm, Side side) noexcept;
/// Step 2's looking pose, moved aside by the current search shift.
Pose shifted_looking_pose(const StepContext& c) noexcept;
void request_looking(StepContext& c, bool new_motion) noexcept;
/// Asks the core whether `side`'s arm could make step 5 and 6 on the estimate so far.
void ask_reach(StepContext& c, Side side) noexcept;
/// Whether the hand camera sees the estimate's wheel (not another lit in view).
bool same_wheel(const StepContext& c, const HandView& hand) noexcept;
/// The wheel's angle about the estimate's normal, of an LED direction (one of four alike).
double wheel_angle(const StepContext& c, const Eigen::Vector3d& led_base) noexcept;

/// Ends the job as failed for `why` through Aborting (first back out along the approach line when
/// `leave_along_line`); the transition's reason is `transition`, or `why` when kNone.
StepOutcome abort_job(StepContext& c, Reason why, bool leave_along_line,
                      Reason transition = Reason::kNone) noexcept;
/// This arm gives the valve to the other for `why`, or, the other tried already, the job fails.
StepOutcome try_other_arm(StepContext& c, Reason why) noexcept;
/// Step 2 for `side`'s arm on the valve at theta, once the other arm is out of its way: when
/// the other is not (it is not parked and `side` works across, or it worked across itself), Park
/// takes it to its park posture first. `joint_space`: the looking pose is gone to in joint space.
StepOutcome start_arm_search(StepContext& c, Side side, Reason why, bool joint_space) noexcept;

/// Return and abort: back to the posture step 5 began from (in joint space, else by the servo),
/// then the looking pose. Whether the pose part is under way (false while the joint part runs or
/// starts).
[[nodiscard]] bool request_return(StepContext& c, bool start) noexcept;
/// Park's motions for the active arm, phase by phase from c.s.park.phase (set before the start);
/// true once it stands at its park posture.
[[nodiscard]] bool request_park(StepContext& c, bool start) noexcept;
/// Step 6c, back at the standoff after a turn: nothing when it does not apply or is over;
/// else this tick's outcome (stay while it looks, or in again for the rest of a short turn).
[[nodiscard]] std::optional<StepOutcome> verify_turn(StepContext& c) noexcept;

// The steps, one per state (Paused and Fault only hold).
StepOutcome step_idle(StepContext& c) noexcept;
StepOutcome step_head_search(StepContext& c) noexcept;
StepOutcome step_arm_search(StepContext& c) noexcept;
StepOutcome step_zoom(StepContext& c) noexcept;
StepOutcome step_pose_estimation(StepContext& c) noexcept;
StepOutcome step_alignment(StepContext& c) noexcept;
StepOutcome step_approach(StepContext& c) noexcept;
StepOutcome step_turn(StepContext& c) noexcept;
StepOutcome step_retract(StepContext& c) noexcept;
StepOutcome step_return(StepContext& c) noexcept;
StepOutcome step_wait(StepContext& c) noexcept;
StepOutcome step_park(StepContext& c) noexcept;
StepOutcome step_abort(StepContext& c) noexcept;

}  // namespace fsm::detail
