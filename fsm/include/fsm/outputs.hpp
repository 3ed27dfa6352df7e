#pragma once
/// What the machine asks for each tick: one arm motion, the head, and what happened (a
/// transition, a finished job, a command acknowledgement). Plain fixed-size data.

#include <cstdint>

#include "fsm/job.hpp"
#include "fsm/state.hpp"
#include "kinematics/types.hpp"

namespace fsm {

enum class ArmMode : std::uint8_t {
  kHold = 0,  ///< zero velocity
  kPose,      ///< drive `frame` to `target` with the DLS law, eq. (15)
  kLine,      ///< move `frame` along the straight line from where it is to `target` at `speed`
  kTurn,      ///< rotate the last joint by `turn_rad` at `speed` [rad/s]
  kJoint,     ///< straight in joint space to `joint_target` (back the way a planned move came)
};

struct ArmRequest {
  std::uint32_t id = 0;  ///< changes whenever the request changes, so the core can re-plan
  kinematics::Side side = kinematics::Side::kLeft;
  ArmMode mode = ArmMode::kHold;
  kinematics::ToolFrame frame = kinematics::ToolFrame::kGripper;
  kinematics::Pose target = kinematics::Pose::Identity();
  double speed = 0.0;
  double turn_rad = 0.0;
  double position_tolerance_m = 0.001;  ///< "reached" within this (kPose, kLine)
  double orientation_tolerance_rad = 0.0035;
  /// kPose: find a posture for `target` by inverse kinematics first (several seeds: the wrist
  /// flipped, the elbow swung) and go there in joint space when the servo's own way would run
  /// into a limit. No posture at all: unreachable at once, without the stall wait.
  bool plan = false;
  /// With plan: go to the posture found in joint space even when the servo's own way seems to
  /// have room: it has just stalled, or the arm comes from a posture on the robot's other side,
  /// where the damped servo's way across passes near the wrist's singularity.
  bool joint_space = false;
  /// With plan: the straight line that follows must end at `line_end` inside the limits too.
  bool has_line_end = false;
  kinematics::Pose line_end = kinematics::Pose::Identity();
  /// With has_line_end: the last joint must then still turn the tool by this much (step 6b).
  double turn_after_rad = 0.0;
  kinematics::JointVector joint_target = kinematics::JointVector::Zero();  ///< kJoint
  /// kPose, kLine: > 0: unreachable after this long without progress, instead of the core's
  /// stall_timeout_s (a move that only has to go as far as it can, such as a park's back-off).
  double stall_s = 0.0;
  /// With plan: the wheel the hand works at, whose plane (through wheel_point, normal towards the
  /// robot) a joint-space part keeps the hand in front of: its neighbours stand in that layer.
  bool keep_in_front = false;
  Eigen::Vector3d wheel_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d wheel_normal = -Eigen::Vector3d::UnitX();
};

/// A question for the core, answered next tick in Inputs::reach: can arm `side` hold `target` and
/// then run the straight line to `line_end` and turn by `turn_after_rad`, with any of `rolls`
/// grips `roll_step_rad` apart about the target's z? Asked before committing an arm to a valve.
/// The grips are tried until one's posture keeps `good_margin` (fsm::plan_posture); the answer
/// carries the roomiest found.
struct ReachQuery {
  bool ask = false;
  kinematics::Side side = kinematics::Side::kLeft;
  kinematics::Pose target = kinematics::Pose::Identity();
  kinematics::Pose line_end = kinematics::Pose::Identity();
  double turn_after_rad = 0.0;
  int rolls = 1;
  double roll_step_rad = 0.0;
  double good_margin = 0.05;
};

struct HeadRequest {
  bool move = false;
  double target_rad = 0.0;
  double speed_rad_s = 0.0;
};

struct Transition {
  bool happened = false;
  State from = State::kIdle;
  State to = State::kIdle;
  Reason reason = Reason::kNone;
  double t = 0.0;
};

struct JobResult {
  bool happened = false;
  Job job;
  bool success = false;
  Reason reason = Reason::kNone;
};

struct CommandAck {
  bool happened = false;
  std::uint32_t command_id = 0;
  bool accepted = false;
  const char* why = "";  ///< a static string: why it was rejected
};

/// The valve estimate in the base frame that steps 5-6 act on (after the filter of sec. 4).
struct ValveEstimate {
  bool valid = false;
  Eigen::Vector3d p_base = Eigen::Vector3d::Zero();
  Eigen::Vector3d n_base = -Eigen::Vector3d::UnitX();
  Eigen::Vector3d led_base = Eigen::Vector3d::UnitZ();
  double alpha = 0.0, beta = 0.0, phi = 0.0;
  int samples_used = 0;
};

struct Outputs {
  ArmRequest arm;
  HeadRequest head;
  Transition transition;
  JobResult job_result;
  CommandAck ack;
  Reason notice = Reason::kNone;  ///< worth an event but not a transition (A1 broken, stale data)
  ReachQuery reach;
};

}  // namespace fsm
