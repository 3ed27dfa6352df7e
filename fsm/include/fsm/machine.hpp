#pragma once
/// fsm::Machine: the operating procedure of sec. 4 (Fig. 6) as an explicit finite-state machine.
/// Pure: step() reads the inputs of one tick and writes that tick's outputs; no clock, threads,
/// I/O or allocation of its own, so the real-time daemon and the lock-step runner drive the very
/// same object and a test can feed it synthetic inputs step by step.

#include "fsm/alignment.hpp"
#include "fsm/inputs.hpp"
#include "fsm/normal_vote.hpp"
#include "fsm/outputs.hpp"
#include "fsm/params.hpp"
#include "fsm/sample_filter.hpp"
#include "fsm/state.hpp"

namespace fsm {

class Machine {
 public:
  explicit Machine(const MachineParams& params) noexcept : params_(params) {}

  /// One tick. Never throws; every situation leads to a transition, a request or a counter.
  void step(const Inputs& in, Outputs& out) noexcept;

  State state() const noexcept { return state_; }
  Reason last_reason() const noexcept { return last_reason_; }
  /// The state a pause or fault interrupted.
  State interrupted_state() const noexcept { return resume_state_; }
  bool has_job() const noexcept { return job_active_; }
  const Job& job() const noexcept { return job_; }
  const JobQueue& queue() const noexcept { return queue_; }
  kinematics::Side active_arm() const noexcept { return side_; }
  /// theta saved by Head Search [rad].
  double theta() const noexcept { return theta_; }
  const ValveEstimate& estimate() const noexcept { return estimate_; }
  int samples_collected() const noexcept { return filter_.size(); }
  /// Assumption A1 broken: more than one lit set seen, the machine refuses to pick one.
  bool multiple_lit_valves() const noexcept { return multiple_lit_; }
  /// The active hand camera's data is stale: the arm holds.
  bool holding_for_stale_data() const noexcept { return stale_hold_; }
  const MachineParams& params() const noexcept { return params_; }

 private:
  void step_states(const Inputs& in, Outputs& out) noexcept;
  void go(State to, Reason why, const Inputs& in, Outputs& out) noexcept;
  void handle_command(const Inputs& in, Outputs& out) noexcept;
  void start_next_job(const Inputs& in, Outputs& out, State first) noexcept;
  void finish_job(bool success, Reason why, Outputs& out) noexcept;
  void request(ArmMode mode, kinematics::ToolFrame frame, const kinematics::Pose& target, double speed,
               double turn_rad, bool new_motion) noexcept;
  void hold() noexcept;
  void request_alignment(bool new_motion) noexcept;
  /// The last joint's whole turn for the job: angle, play and slip allowance (signed, cw > 0).
  double whole_turn_rad() const noexcept;
  /// Turns the alignment to the wheel's next symmetric grip; false when all have been tried.
  bool next_grip() noexcept;
  /// Step 3's camera pose for the current leg: at d + zoom_via_m, then at d.
  kinematics::Pose zoom_target(const Inputs& in) const noexcept;
  /// What `side`'s last joint has, and needs, for that turn.
  WristRoom wrist_room(const ArmState& arm, kinematics::Side side) const noexcept;
  /// Step 2's looking pose, moved aside by the current search shift.
  kinematics::Pose shifted_looking_pose() const noexcept;
  void request_looking(bool new_motion) noexcept;
  static constexpr int kSearchShifts = 4;
  /// Asks the core whether `side`'s arm could make step 5 and 6 on the estimate so far.
  void ask_reach(const Inputs& in, kinematics::Side side, Outputs& out) const noexcept;
  /// Return and abort: back to the posture step 5 began from (in joint space, else by the servo),
  /// then the looking pose.
  /// Returns whether the pose part is under way (false while the joint part runs or starts).
  bool request_return(const Inputs& in, bool start) noexcept;
  /// Step 6c, back at the standoff after a turn: true while it looks at the wheel, or when it
  /// goes in again for the rest of a turn that fell short (then it has changed state).
  bool verify_turn(const Inputs& in, bool new_hand, const HandView& hand, Outputs& out) noexcept;
  /// Whether the hand camera sees the estimate's wheel (not another lit in view).
  bool same_wheel(const HandView& hand) const noexcept;
  /// The wheel's angle about the estimate's normal, of an LED direction (one of four alike).
  double wheel_angle(const Eigen::Vector3d& led_base) const noexcept;
  bool motion_reached(const Inputs& in) const noexcept;
  bool motion_unreachable(const Inputs& in) const noexcept;
  void head_search(const Inputs& in, Outputs& out) noexcept;
  void try_other_arm(const Inputs& in, Outputs& out) noexcept;
  /// Step 2 for `side`'s arm on the valve at theta_, once the other arm is out of its way: when
  /// the other is not (it is not parked and `side` works across, or it worked across itself), Park
  /// takes it to its park posture first. `joint_space`: the looking pose is gone to in joint space.
  void start_arm_search(const Inputs& in, Outputs& out, kinematics::Side side, Reason why,
                        bool joint_space) noexcept;
  /// Park's motions for side_'s arm, phase by phase from park_phase_ (set before the start);
  /// true once it stands at its park posture.
  bool request_park(const Inputs& in, bool start) noexcept;
  /// The side of the robot the valve at theta_ is on (its arm's own side).
  kinematics::Side valve_side() const noexcept {
    return theta_ >= 0.0 ? kinematics::Side::kLeft : kinematics::Side::kRight;
  }
  /// Ends the job as failed for `why` through Aborting (first back out along the approach line when
  /// `leave_along_line`); the transition's reason is `transition`, or `why` when kNone.
  void abort_job(Reason why, bool leave_along_line, const Inputs& in, Outputs& out,
                 Reason transition = Reason::kNone) noexcept;
  bool valve_in_view(const HandView& v) const noexcept { return v.fresh && v.lit_sets == 1 && v.has_pose; }
  double in_state(const Inputs& in) const noexcept { return in.t - entered_t_; }

  MachineParams params_;
  State state_ = State::kIdle;
  State resume_state_ = State::kIdle;
  Reason last_reason_ = Reason::kStart;
  double entered_t_ = 0.0;

  JobQueue queue_;
  Job job_;
  bool job_active_ = false;
  std::uint32_t next_job_id_ = 1;
  int search_attempts_ = 0;

  kinematics::Side side_ = kinematics::Side::kLeft;
  bool tried_other_arm_ = false;
  double theta_ = 0.0;
  double head_direction_ = 1.0;
  bool multiple_lit_ = false;
  bool stale_hold_ = false;

  ArmRequest arm_;
  ArmRequest held_request_;  ///< the request a stale-data hold or pause interrupted
  std::uint32_t next_request_id_ = 1;

  double reached_t_ = -1.0;   ///< when the current motion was first reported reached
  double last_leds_t_ = 0.0;  ///< last time the active hand camera saw the valve
  std::uint64_t last_hand_seq_ = 0;
  Eigen::Vector3d zoom_valve_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d zoom_normal_ = -Eigen::Vector3d::UnitX();
  Eigen::Vector3d zoom_seen_from_ = Eigen::Vector3d::Zero();  ///< camera position when step 3 began
  bool zoom_valve_valid_ = false;
  bool zoom_lost_ = false;      ///< this arm's zoom lost the wheel once: step 2 may estimate directly
  bool zoom_via_done_ = false;  ///< step 3's first leg, to d + zoom_via_m, is over

  SampleFilter filter_;
  ValveEstimate estimate_;
  kinematics::Pose looking_ = kinematics::Pose::Identity();
  kinematics::Pose pre_approach_ = kinematics::Pose::Identity();
  kinematics::Pose inserted_ = kinematics::Pose::Identity();
  bool inside_wheel_ = false;  ///< the fingers may be in the wheel: leave along the line
  int abort_phase_ = 0;
  Reason abort_reason_ = Reason::kNone;
  bool job_turned_ = false;
  bool turn_tracking_ = false;  ///< step 6: the wheel's angle is being watched through its LEDs
  double wheel_turned_ = 0.0;   ///< signed about n [rad]
  double turn_last_angle_ = 0.0;
  double turn_last_seen_t_ = -1.0;
  double turn_extra_rad_ = 0.0;     ///< turned on beyond the plan after a slip
  double turn_goal_rad_ = 0.0;      ///< this turn's angle: the job's, or the rest step 6c made up
  double turn_play_now_rad_ = 0.0;  ///< ... and the play it adds: the configured, or the one seen
  bool turn_made_up_ = false;       ///< step 6c went in again for the rest (once per job)
  bool verifying_ = false;          ///< step 6c: looking at the wheel from the standoff
  double verify_t0_ = 0.0;
  int verify_count_ = 0;
  double verify_sum_ = 0.0;    ///< the views' turn errors about n [rad]
  double same_wheel_t_ = 0.0;  ///< step 6c's estimate: this wheel last seen
  int refine_led_count_ = 0;   ///< step 5 at the standoff: the LEDs' angle, against step 4's
  double refine_led_sum_ = 0.0;
  double turn_ref_angle_ = 0.0;  ///< the wheel's angle before the turn, from the standoff [rad]
  int refine_left_ = 0;          ///< step 5: centre samples still to take at the standoff
  int refine_count_ = 0;
  Eigen::Vector3d refine_sum_ = Eigen::Vector3d::Zero();
  int refine_normal_count_ = 0;  ///< ... and normals within kRefineNormalGate of step 4's
  Eigen::Vector3d refine_normal_sum_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d approach_shift_ = Eigen::Vector3d::Zero();  ///< step 6a: lateral servo correction
  bool wrist_first_ = false;   ///< step 5 begins with a last-joint turn of wrist_roll_
  bool room_checked_ = false;  ///< step 5: the turn's room checked on the posture at the standoff
  kinematics::JointVector q_back_ = kinematics::JointVector::Zero();  ///< posture when step 5 began
  kinematics::Pose back_pose_ = kinematics::Pose::Identity();         ///< the gripper there
  bool has_q_back_ = false;
  int grips_tried_ = 0;
  bool regrip_ = false;  ///< retracting from a line that ran into a limit, to align with the next grip
  bool swap_after_retract_ = false;  ///< retracting from this arm's last grip, for the other arm
  int search_shift_ = 0;             ///< step 2: 0 the looking pose itself, k the k-th pose beside it
  /// Step 2 from afar (an arm at rest out beside a panel): first straight in to the looking
  /// radius with the orientation kept, so the hand neither swings nor slides along a panel.
  enum class Retreat { kUndecided, kGoing, kDone };
  Retreat retreat_ = Retreat::kUndecided;
  int reach_check_ = 3;         ///< step 3: 0 to ask, 1 this arm asked, 2 the other asked, 3 settled
  double reach_margin_ = -1.0;  ///< step 3: this arm's answer (-1: unreachable)
  Eigen::Vector3d zoom_led_ =
      Eigen::Vector3d::UnitZ();  ///< step 5: symmetric grips tried after the first was out of reach
  /// Return: 0 backing off, 1 joint space to q_back_, 2 the servo to back_pose_ (the joint path
  /// was refused), 3 the looking pose (planned), 4 the looking pose by the servo's own way.
  int return_phase_ =
      3;  ///< 0 back off, 1 joint way back, 2 servo way back, 5 out as step 3 came, 3-4 looking pose
  kinematics::Pose via_out_ = kinematics::Pose::Identity();  ///< the return's way out along the view axis
  double return_apart_start_ = 0.0;  ///< the arms' distance when the return's back-off began
  NormalVote normal_vote_;           ///< steps 2-4: which of the mirror normals is the wheel's
  double wrist_roll_ = 0.0;
  bool plan_looking_ = false;
  bool plan_zoom_ = false;
  // Two arms, one working at a time (sec. 4): where the idle one stands, so the other never
  // reaches through it.
  bool parked_[2] = {false, false};         ///< at its park posture since it last moved
  bool worked_across_[2] = {false, false};  ///< it last worked on the other side's panel
  /// Park moves side_'s arm (the one in the way); this arm works once it is parked.
  kinematics::Side park_next_side_ = kinematics::Side::kLeft;
  /// 0 backing the gripper out, 1 joint space to q_back_, 2 folding shoulder and elbow where it
  /// stands, 3 joint space to the park posture
  int park_phase_ = 2;
  bool park_then_joint_space_ = false;  ///< how the working arm then goes to its looking pose
};

}  // namespace fsm
