#pragma once
/// What the machine sees each tick: time, robot state, the newest vision results (already
/// checked for staleness by the control core), feedback on the current motion and at most one
/// operator command. Plain fixed-size data.

#include <array>
#include <cstdint>
#include <limits>

#include "fsm/job.hpp"
#include "kinematics/types.hpp"

namespace fsm {

/// The head camera's newest result.
struct HeadView {
  bool fresh = false;        ///< younger than the configured age; stale results are ignored
  std::uint64_t seq = 0;     ///< increments with every new frame result
  int lit_sets = 0;          ///< sets of four lit LEDs in view (A1: at most one)
  bool in_roi = false;       ///< the set lies in the region R of Fig. 8
  double bearing_rad = 0.0;  ///< direction of the set about base z (head angle + offset in view),
                             ///< 0 with no set in view
  /// The wheel centre from the head camera's pose estimate of the set [m] (coarse: the head sees
  /// the square a few tens of pixels across); valid with has_position.
  bool has_position = false;
  Eigen::Vector3d p_base = Eigen::Vector3d::Zero();
};

/// A hand camera's newest result, with the valve estimate moved into the base frame by the core
/// (using the camera pose at the frame's capture time).
struct HandView {
  bool fresh = false;
  std::uint64_t seq = 0;
  int lit_sets = 0;  ///< 0: none, 1: the valve, >1: ambiguous
  bool has_pose = false;
  Eigen::Vector3d p_base = Eigen::Vector3d::Zero();           ///< wheel centre [m]
  Eigen::Vector3d n_base = -Eigen::Vector3d::UnitX();         ///< wheel normal, pointing toward the camera
  Eigen::Vector3d n_mirror_base = -Eigen::Vector3d::UnitX();  ///< its mirror about the line of sight
  Eigen::Vector3d led_base = Eigen::Vector3d::UnitZ();        ///< unit vector from the centre to one LED
  Eigen::Vector3d p_cam = Eigen::Vector3d::Zero();            ///< wheel centre in the camera frame [m]
  double alpha = 0.0;                                         ///< pitch, eq. (1) [rad]
  double beta = 0.0;                                          ///< yaw, eq. (2) [rad]
  double phi = 0.0;                                           ///< roll, eq. (3) [rad]
};

struct ArmState {
  bool valid = false;
  kinematics::JointVector q = kinematics::JointVector::Zero();
  kinematics::Pose camera = kinematics::Pose::Identity();   ///< base -> hand camera (nominal FK)
  kinematics::Pose gripper = kinematics::Pose::Identity();  ///< base -> gripper endpoint
};

/// How the current arm request is going, from the control core.
struct MotionFeedback {
  std::uint32_t request_id = 0;  ///< the request this refers to
  bool reached = false;          ///< converged (pose), at the end (line), done (turn)
  bool unreachable = false;      ///< stalled short of the target: out of reach or at a limit
  /// A planned pose's joint-space part has begun (after its retreat), from joint_from [rad].
  bool joint_started = false;
  kinematics::JointVector joint_from = kinematics::JointVector::Zero();
};

enum class CommandKind : std::uint8_t { kNone = 0, kTarget, kPause, kResume, kAbort, kStop };

struct Command {
  static constexpr int kMaxJobs = 16;
  CommandKind kind = CommandKind::kNone;
  std::uint32_t id = 0;  ///< echoed in the acknowledgement
  std::array<Job, kMaxJobs> jobs{};
  int job_count = 0;
};

/// The core's answer to the previous tick's ReachQuery.
struct ReachAnswer {
  bool answered = false;
  kinematics::Side side = kinematics::Side::kLeft;
  bool reachable = false;
  double margin = -1.0;  ///< the roomiest grip's posture margin (fsm::plan_posture); -1: none
};

struct Inputs {
  double t = 0.0;                ///< monotonic time [s]
  double head_angle = 0.0;       ///< head pan [rad]
  std::array<ArmState, 2> arms;  ///< by kinematics::Side
  HeadView head;
  std::array<HandView, 2> hands;  ///< by kinematics::Side
  MotionFeedback motion;
  ReachAnswer reach;
  std::uint32_t faults = 0;  ///< Faults flags raised by the core; non-zero: fault
  /// The least distance between the two arms' centre lines (kinematics/arm_clearance.hpp) [m];
  /// infinite while either arm's reading is missing.
  double arms_apart_m = std::numeric_limits<double>::infinity();
  Command command;
};

}  // namespace fsm
