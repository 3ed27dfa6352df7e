#pragma once
/// Not API: the state fsm::Machine's steps share (fsm/src/steps/), held by value in the Machine so
/// it needs no allocation. Only fsm/src reads or writes it.

#include <cstdint>

#include "fsm/inputs.hpp"
#include "fsm/job.hpp"
#include "fsm/normal_vote.hpp"
#include "fsm/outputs.hpp"
#include "fsm/sample_filter.hpp"

namespace fsm::detail {

/// Step 2 from afar (an arm at rest out beside a panel): first straight in to the looking radius
/// with the orientation kept, so the hand neither swings nor slides along a panel.
enum class Retreat : std::uint8_t { kUndecided, kGoing, kDone };

/// Step 3's question to the core: can this arm align and turn, and if not, can the other?
enum class ReachCheck : std::uint8_t { kAsk, kAskedThisArm, kAskedOtherArm, kSettled };

/// What a retract is for besides the way back.
enum class RetractFor : std::uint8_t {
  kReturn,    ///< after the turn: verify, then back to the looking pose
  kNextGrip,  ///< out of a line that ran into a limit, to align with the next grip
  kOtherArm,  ///< out of the line of this arm's last grip, for the other arm
};

/// Return (and Aborting once out of the wheel): back the way the arm came in.
enum class ReturnPhase : std::uint8_t {
  kBackOff,         ///< along the wheel's axis, clear of it and its neighbours
  kJointWayBack,    ///< joint space to the posture step 5 began from
  kServoWayBack,    ///< the servo there, the joint path refused
  kOutAlongView,    ///< out along the camera's view axis, the way step 3 came in
  kLookingPlanned,  ///< the looking pose, planned
  kLookingServo,    ///< the looking pose by the servo's own way
};

enum class ParkPhase : std::uint8_t {
  kBackOut,       ///< the gripper backs out along its axis
  kJointWayBack,  ///< joint space to the posture step 5 began from
  kFold,          ///< shoulder and elbow folded where the arm stands
  kToPosture,     ///< joint space to the park posture
};

enum class AbortPhase : std::uint8_t {
  kAlongLine,  ///< inside or near the wheel: out along the approach line first
  kReturn,     ///< then the way back, as Return
};

/// What one job owns: a new job starts from JobContext{} (and its job and turn).
struct JobContext {
  Job job;
  double turn_goal_rad = 0.0;      ///< this turn's angle: the job's, or the rest step 6c made up
  double turn_play_now_rad = 0.0;  ///< ... and the play it adds: the configured, or the one seen
  bool turned = false;             ///< step 6b ended: the valve counts as turned
  bool turn_made_up = false;       ///< step 6c went in again for the rest (once per job)
  bool verifying = false;          ///< step 6c: looking at the wheel from the standoff
  int search_attempts = 0;
  bool tried_other_arm = false;
  bool zoom_lost = false;  ///< this arm's zoom lost the wheel once: step 2 may estimate directly
  RetractFor retract_for = RetractFor::kReturn;
  bool inside_wheel = false;  ///< the fingers may be in the wheel: leave along the line
  bool has_q_back = false;    ///< q_back and back_pose hold step 5's start
  kinematics::JointVector q_back = kinematics::JointVector::Zero();  ///< posture when step 5 began
  kinematics::Pose back_pose = kinematics::Pose::Identity();         ///< the gripper there
  NormalVote normal_vote;  ///< steps 2-4: which of the mirror normals is the wheel's
  ValveEstimate estimate;
};

struct SearchState {
  Retreat retreat = Retreat::kUndecided;
  int shift = 0;  ///< 0 the looking pose itself, k the k-th pose beside it
  bool plan_looking = false;
};

struct ZoomState {
  Eigen::Vector3d valve = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = -Eigen::Vector3d::UnitX();
  Eigen::Vector3d seen_from = Eigen::Vector3d::Zero();  ///< camera position when step 3 began
  Eigen::Vector3d led = Eigen::Vector3d::UnitZ();
  bool valid = false;
  bool via_done = false;  ///< the first leg, to d + zoom_via_m, is over
  bool plan = false;      ///< the zoom pose stalled once: planned now
  ReachCheck reach_check = ReachCheck::kSettled;
  double reach_margin = -1.0;  ///< this arm's answer (-1: unreachable)
};

struct AlignState {
  kinematics::Pose pre_approach = kinematics::Pose::Identity();
  kinematics::Pose inserted = kinematics::Pose::Identity();
  int grips_tried = 0;
  bool wrist_first = false;  ///< begins with a last-joint turn of wrist_roll
  double wrist_roll = 0.0;
  bool room_checked = false;  ///< the turn's room checked on the posture at the standoff
  int refine_left = 0;        ///< centre samples still to take at the standoff
  int refine_count = 0;
  Eigen::Vector3d refine_sum = Eigen::Vector3d::Zero();
  int refine_normal_count = 0;  ///< ... and normals within kRefineNormalGate of step 4's
  Eigen::Vector3d refine_normal_sum = Eigen::Vector3d::Zero();
  int refine_led_count = 0;  ///< the LEDs' angle at the standoff, against step 4's
  double refine_led_sum = 0.0;
  Eigen::Vector3d approach_shift = Eigen::Vector3d::Zero();  ///< step 6a: lateral servo correction
};

struct TurnState {
  bool tracking = false;      ///< the wheel's angle is being watched through its LEDs
  double wheel_turned = 0.0;  ///< signed about n [rad]
  double last_angle = 0.0;
  double last_seen_t = -1.0;
  double extra_rad = 0.0;  ///< turned on beyond the plan after a slip
  double ref_angle = 0.0;  ///< the wheel's angle before the turn, from the standoff [rad]
};

struct VerifyState {
  double t0 = 0.0;
  int count = 0;
  double sum = 0.0;           ///< the views' turn errors about n [rad]
  double same_wheel_t = 0.0;  ///< step 6c's estimate: this wheel last seen
};

struct ReturnState {
  ReturnPhase phase = ReturnPhase::kLookingPlanned;
  kinematics::Pose via_out = kinematics::Pose::Identity();  ///< the way out along the view axis
  double apart_start = 0.0;                                 ///< the arms' distance when the back-off began
};

/// Two arms, one working at a time (sec. 4): where the idle one stands, so the other never
/// reaches through it.
struct ParkState {
  ParkPhase phase = ParkPhase::kFold;
  kinematics::Side next_side = kinematics::Side::kLeft;  ///< the arm that works once parked
  bool then_joint_space = false;           ///< how the working arm then goes to its looking pose
  bool parked[2] = {false, false};         ///< at its park posture since it last moved
  bool worked_across[2] = {false, false};  ///< it last worked on the other side's panel
};

struct AbortState {
  AbortPhase phase = AbortPhase::kAlongLine;
  Reason reason = Reason::kNone;
};

/// Step 1's sweeps since it was entered. A full sweep runs from one end of the pan range
/// (head_sweep_min_rad, head_sweep_max_rad) to the other: the partial leg from where the head
/// stood does not count, nor a leg turned back towards a set before it reached the other end.
struct SweepState {
  int last_end = 0;  ///< the end last reached: -1 min, +1 max, 0 none yet
  int full_sweeps = 0;
};

/// Everything else the steps share; lives as long as the Machine.
struct StepState {
  kinematics::Side side = kinematics::Side::kLeft;
  double theta = 0.0;         ///< saved by Head Search [rad]
  bool head_located = false;  ///< Head Search also measured where the valve is: head_valve
  Eigen::Vector3d head_valve = Eigen::Vector3d::Zero();
  double head_direction = 1.0;
  SweepState sweep;
  bool multiple_lit = false;
  bool stale_hold = false;

  ArmRequest arm;
  ArmRequest held_request;    ///< the request a stale-data hold or pause interrupted
  double turn_from_q7 = 0.0;  ///< the last joint [rad] when the current request began (a turn: its start)
  std::uint32_t next_request_id = 1;

  double reached_t = -1.0;   ///< when the current motion was first reported reached
  double last_leds_t = 0.0;  ///< last time the active hand camera saw the valve
  std::uint64_t last_hand_seq = 0;

  kinematics::Pose looking = kinematics::Pose::Identity();
  SampleFilter filter;
  SearchState search;
  ZoomState zoom;
  AlignState align;
  TurnState turn;
  VerifyState verify;
  ReturnState ret;
  ParkState park;
  AbortState abort;
};

}  // namespace fsm::detail
