#pragma once
/// fsm::ControlCore: the one function the 20 ms tick calls. It checks the robot reading, takes
/// the newest camera observations (a result older than max_measurement_age_s is stale and never
/// moves the arm), moves them into the base frame with the camera pose at capture time, steps
/// the Machine, runs the kinematic controller (sec. 5.2) for the requested motion and returns
/// joint velocity commands that are finite, inside the position and velocity limits and
/// acceleration-limited (they ramp, they never jump). No allocation, no locks, no I/O: the
/// real-time daemon and the lock-step runner call the very same code. Planning (postures, reach,
/// joint-path clearance) is asked of a PlannerPort (fsm/planner.hpp): the daemon's answers from
/// its own thread, the lock-step runner's in the tick that asks.

#include <array>
#include <cstdint>

#include "fsm/camera_observation.hpp"
#include "fsm/core_params.hpp"
#include "fsm/faults.hpp"
#include "fsm/joint_legs.hpp"
#include "fsm/machine.hpp"
#include "fsm/planner.hpp"
#include "fsm/posture_plan.hpp"
#include "kinematics/arm.hpp"
#include "kinematics/arm_clearance.hpp"
#include "kinematics/arm_data.hpp"
#include "kinematics/control_law.hpp"
#include "kinematics/head.hpp"
#include "kinematics/joint_turn.hpp"
#include "kinematics/line_reference.hpp"

namespace fsm {

/// The robot's joint reading as the backend gives it.
struct RobotReading {
  bool valid = false;
  bool rejected = false;  ///< the backend refused it (a missing joint, a jump): robot_reading_bad
  double stamp_t = 0.0;   ///< when it was read [s], same clock as tick time
  std::array<kinematics::JointVector, 2> q{kinematics::JointVector::Zero(), kinematics::JointVector::Zero()};
  double head_pan = 0.0;
};

struct CoreInputs {
  double t = 0.0;  ///< tick time [s]
  RobotReading robot;
  std::array<CameraObservation, kCameras> cameras;  ///< the newest result of each camera
  Command command;                                  ///< at most one per tick
  std::uint32_t missed_periods = 0;                 ///< periods the driver missed before this tick
  bool overrun_fault = false;                       ///< the driver saw too many overruns in a row
};

/// What the core tells the outside world about the tick (status, not commands).
struct CoreStatus {
  State state = State::kIdle;
  Phase phase = Phase::kNone;  ///< where the state is within its own procedure
  Reason reason = Reason::kStart;
  std::uint32_t faults = 0;
  double position_error_m = 0.0;
  double orientation_error_rad = 0.0;
  double damping = 0.0;
  double manipulability = 0.0;
  /// The active arm's last control step (eqs. (7), (8), (11), (14)), for plots like Fig. 12-13.
  kinematics::Twist error = kinematics::Twist::Zero();              ///< e = [e_p; e_o], base frame
  kinematics::JointVector u = kinematics::JointVector::Zero();      ///< J* K e [rad/s]
  kinematics::JointVector u_opt = kinematics::JointVector::Zero();  ///< null-space term [rad/s]
  bool stale_hold = false;
  std::uint64_t ticks = 0;
  std::uint64_t held_for_missed_period = 0;
  std::uint64_t stale_ticks = 0;
  std::uint64_t arm_guard_stops = 0;  ///< commands dropped because they neared the other arm
  std::uint32_t plan_request = 0;     ///< the last planned pose request (fsm::plan_posture) ...
  PosturePlan plan;                   ///< ... and its plan: where a step's time went
  ReachAnswer reach;                  ///< the last reach query's answer (step 3)
};

struct CoreOutputs {
  std::array<kinematics::JointVector, 2> qdot{kinematics::JointVector::Zero(),
                                              kinematics::JointVector::Zero()};
  double head_velocity = 0.0;  ///< [rad/s]
  Outputs machine;             ///< transitions, job results, acks, notices of this tick
  CoreStatus status;
};

class ControlCore {
 public:
  /// The arms and head are the controller's nominal model; they must outlive the core.
  /// `planner` (may be null: the core's own InlinePlanner, answering in the tick that asks) is
  /// where plans are asked for; it must outlive the core.
  ControlCore(const kinematics::Arm& left, const kinematics::Arm& right, const kinematics::Head& head,
              const CoreParams& params, PlannerPort* planner = nullptr) noexcept;

  /// One control period. RT-safe: noexcept, no allocation, no locks, no I/O.
  void tick(const CoreInputs& in, CoreOutputs& out) noexcept;

  const Machine& machine() const noexcept { return machine_; }
  const CoreParams& params() const noexcept { return params_; }

 private:
  static constexpr int kHistory = 64;  ///< 1.28 s of camera poses at 20 ms

  /// The history slot of the newest reading at or before t (ties: the lowest slot); with
  /// or_oldest, the oldest reading when all are after t; -1 when there is none.
  int history_at(double t, bool or_oldest) const noexcept;
  const kinematics::Pose& camera_pose_at(int side, double t) const noexcept;
  double head_pan_at(double t) const noexcept;
  HandView hand_view(int side, const CameraObservation& o, double now) const noexcept;
  void run_arm(const CoreInputs& in, const ArmRequest& req, CoreOutputs& out) noexcept;
  /// One tick of a joint-space move to `goal`; true once there.
  bool joint_step(const CoreInputs& in, const kinematics::JointVector& q, const kinematics::JointVector& goal,
                  kinematics::JointVector& qdot, bool& unreachable) noexcept;
  /// Asks for the motion's plan (plan_); the arm holds until it is answered.
  void ask_plan(PlanKind kind, const ArmRequest& req, const kinematics::JointVector& q,
                const kinematics::CentreLine& other, double apart) noexcept;
  void apply_plan(const PlanAnswer& answer) noexcept;
  /// Posts `plan_` (again, when the port was full) and takes its answer once it is there.
  bool plan_answered(PlanAnswer& answer) noexcept;
  /// Posts the machine's reach question, or takes its answer, into machine_in_.reach.
  void collect_reach() noexcept;
  void finish(const CoreInputs& in, CoreOutputs& out) noexcept;
  /// A new best error toward the current target (or a target still moving) restarts the stall
  /// clock that calls it unreachable.
  /// An arm's centre line at this tick's reading (data_ holds its joints' positions).
  kinematics::CentreLine centre_line_now(int side) const noexcept;
  void note_progress(double err, double t, bool moving) noexcept;
  void restart_progress(double t) noexcept;

  const kinematics::Arm* arms_[2];
  const kinematics::Head* head_;
  CoreParams params_;
  Machine machine_;
  /// One workspace per arm: each keeps its arm's joint frames of this tick for the controller.
  std::array<kinematics::ArmData, 2> data_;

  // The camera poses and head pans of recent readings, a ring with one stamp per slot (-1: empty).
  std::array<double, kHistory> history_t_{};
  std::array<std::array<kinematics::Pose, kHistory>, 2> camera_history_{};
  std::array<double, kHistory> head_history_pan_{};
  int history_next_ = 0;
  int history_filled_ = 0;   ///< slots written, at most kHistory
  int history_ordered_ = 0;  ///< newest slots whose stamps never decrease, at most kHistory

  Inputs machine_in_;
  std::array<kinematics::JointVector, 2> last_qdot_{kinematics::JointVector::Zero(),
                                                    kinematics::JointVector::Zero()};
  double last_head_velocity_ = 0.0;
  /// Each camera's newest result from a good frame: a missing or garbage frame carries no
  /// measurement, so it leaves the last good one to age out by its own capture time.
  std::array<CameraObservation, kCameras> usable_{};
  int watched_camera_ = -1;       ///< the hand camera vision_down watches (-1: none)
  double watched_since_t_ = 0.0;  ///< ... since this time
  double last_robot_t_ = -1e9;
  bool robot_seen_ = false;
  bool nonfinite_last_tick_ = false;

  // The motion being executed.
  std::uint32_t active_id_ = 0;
  kinematics::LineReference line_{kinematics::Pose::Identity(), Eigen::Vector3d::UnitX(), 0.0, 1.0};
  double line_t0_ = 0.0;
  Eigen::Vector3d line_end_ = Eigen::Vector3d::Zero();  ///< the line's end as planned
  kinematics::ControllerParams line_control_;           ///< control with line_damping_max
  bool joint_move_ = false;                             ///< a planned pose: in joint space first
  kinematics::ArmData scratch_data_;  ///< the arm guard's look-ahead: data_ keeps the reading
  InlinePlanner inline_planner_;
  PlannerPort* planner_;
  std::uint32_t plan_serial_ = 0;
  PlanRequest plan_;           ///< the motion's plan request, while pending_plan_
  bool pending_plan_ = false;  ///< the motion waits for plan_'s answer (the arm holds)
  bool plan_posted_ = false;
  PlanRequest reach_plan_;  ///< the machine's reach question, while pending_reach_
  bool pending_reach_ = false;
  bool reach_posted_ = false;
  bool no_posture_ = false;     ///< a planned pose for which no posture was found: unreachable
  bool joint_refused_ = false;  ///< a joint-space move (or part) whose path passes the other arm: not made
  bool retreat_ = false;        ///< ... after backing out to retreat_pose_
  kinematics::Pose retreat_pose_ = kinematics::Pose::Identity();
  double retreat_apart_start_ = 0.0;  ///< the arms' distance when the retreat began
  bool joint_path_checked_ = false;   ///< the joint-space part's path checked where it begins
  kinematics::JointVector plan_q_ = kinematics::JointVector::Zero();
  JointLegs legs_;  ///< the joint-space part's legs, the last at plan_q_
  int leg_ = 0;     ///< the leg under way
  kinematics::TurnPlan turn_{};
  int converged_ticks_ = 0;
  double best_error_ = 1e9;
  double best_error_t_ = 0.0;
  MotionFeedback feedback_;
  CoreStatus status_;
};

}  // namespace fsm
