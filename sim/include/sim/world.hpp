#pragma once
/// sim::World: the simulated robot and scene, as hardware would present them. The caller
/// commands joint velocities (as Baxter's velocity mode takes them), advances time with
/// step(dt) (so one world runs in real time or in lock-step), and reads noisy joint states and
/// rendered camera frames. Everything else (true poses, valve angles, collisions, the operator's
/// events) is ground truth for the runner and the judge, never for the controller.
///
/// Dynamics per internal step h (RobotSim::internal_step_s): the commanded velocity is clamped
/// to the joint's velocity limit (zero once command_timeout_s passes without a command), the
/// actual velocity follows it with a first-order lag tau (v += (v_cmd - v)(1 - e^{-h/tau})),
/// and the position integrates it and stops at the limits. The true poses come from the
/// perturbed description (sim::perturb_description) through kinematics::forward.
///
/// Deterministic: the same nominal model, scene, seed and call sequence give the same results.
/// Not thread-safe; one owner calls everything. After construction, step() and the read_*
/// functions do not allocate.

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "kinematics/arm.hpp"
#include "kinematics/arm_data.hpp"
#include "kinematics/head.hpp"
#include "kinematics/robot_description.hpp"
#include "sim/camera_renderer.hpp"
#include "sim/render_scene.hpp"
#include "sim/scene.hpp"
#include "sim/valve_physics.hpp"

namespace sim {

using kinematics::JointVector;
using kinematics::Side;

enum class CameraId { kHead = 0, kLeftHand = 1, kRightHand = 2 };
inline constexpr int kCameras = 3;

/// The hand camera of an arm.
inline CameraId hand_camera(Side s) noexcept {
  return s == Side::kLeft ? CameraId::kLeftHand : CameraId::kRightHand;
}
const char* to_string(CameraId c) noexcept;

/// One arm's joint state as the encoders report it.
struct ArmReading {
  double time_s = 0.0;
  JointVector position = JointVector::Zero();  ///< [rad], with encoder noise
  JointVector velocity = JointVector::Zero();  ///< [rad/s], with noise
};

struct HeadReading {
  double time_s = 0.0;
  double pan = 0.0;           ///< [rad], with encoder noise
  double pan_velocity = 0.0;  ///< [rad/s]
};

/// A recorded contact of a gripper with the scene (one record per contact onset).
struct Collision {
  double time_s = 0.0;
  Side side = Side::kLeft;
  GripperPart part = GripperPart::kPalm;
  Obstacle obstacle = Obstacle::kRim;
  int panel = -1;      ///< panel index
  int valve = -1;      ///< flat valve index; -1 for a panel contact
  double depth = 0.0;  ///< deepest penetration seen in the first step [m]
};

/// A valve's true state.
struct ValveState {
  double angle = 0.0;  ///< wheel angle since the start, unwrapped, + = ccw from the front [rad]
  bool lit = false;
  bool fingers_inside[2] = {false, false};  ///< per Side
};

/// What became of one schedule command.
struct CommandStatus {
  bool due = false, lit = false, done = false, timed_out = false;
  double lit_at_s = -1.0, ended_at_s = -1.0;
  double start_angle = 0.0;   ///< valve angle when it lit [rad]
  double end_angle = 0.0;     ///< valve angle when it darkened (or now, while lit) [rad]
  int collisions_before = 0;  ///< size of collisions() when it lit
};

/// The true geometry of a valve, in base and in a camera frame, to score estimates.
struct ValveTruth {
  Eigen::Isometry3d T_base_valve =
      Eigen::Isometry3d::Identity();  ///< mount frame (wheel angle 0); z = wheel axis
  Eigen::Isometry3d T_base_wheel =
      Eigen::Isometry3d::Identity();  ///< rotated by the current wheel angle (the LEDs' frame)
  Eigen::Isometry3d T_cam_wheel = Eigen::Isometry3d::Identity();  ///< in the camera's optical frame
  std::array<Eigen::Vector3d, 4> leds_base{};                     ///< true LED centres [m]
  std::array<Eigen::Vector3d, 4> leds_cam{};
};

class World {
 public:
  /// `nominal` is the model the controller uses; the true robot is it perturbed by
  /// scene.robot.errors with `seed`. `cameras` are the three cameras' intrinsics (head, left,
  /// right). Throws std::invalid_argument when the scene's schedule names no valve.
  World(const kinematics::RobotDescription& nominal, const Scene& scene, std::uint64_t seed,
        const std::array<vision::CameraModel, kCameras>& cameras = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Commands (what a robot driver accepts).
  /// Joint velocity command [rad/s]; clamped to the limits; holds for command_timeout_s.
  void set_arm_velocity(Side side, const JointVector& qdot) noexcept;
  /// Head pan velocity command [rad/s].
  void set_head_velocity(double rad_s) noexcept;
  /// Moves the head at its top speed towards `pan` [rad] and stops there.
  void set_head_target(double pan) noexcept;

  /// Advances simulated time by dt [s] in internal steps. No allocation.
  void step(double dt) noexcept;
  double time() const noexcept { return time_; }

  // Sensors (what the controller may see).
  ArmReading read_arm(Side side) noexcept;
  HeadReading read_head() noexcept;
  /// Renders camera `c` at the current true state into `out` (CV_8UC3). The noise seed follows
  /// the world seed and the frame count, so frames are reproducible.
  void render(CameraId c, cv::Mat& out);

  /// How long after its capture the result of a frame rendered now reaches the controller [s]:
  /// a draw from scene.latency, on a stream of its own (the scene's other noise is unchanged).
  double draw_frame_latency() noexcept;

  // Operator (forwarded by the runner as operator commands).
  /// Pops the next operator event; false when there is none.
  bool poll_event(OperatorEvent& out) noexcept;
  /// Lights or darkens a valve's LEDs by hand (tests, interactive use); the schedule keeps running.
  void set_valve_lit(int valve, bool lit) noexcept;
  const std::vector<CommandStatus>& commands() const noexcept { return status_; }
  /// Every command of the schedule judged (done or timed out) and no valve lit.
  bool schedule_over() const noexcept;
  /// Plays the schedule again from now: every command's at_s counts from the current time and
  /// its status is reset (an operator's day that repeats, for soak runs). Only when
  /// schedule_over() and every event was polled; returns false otherwise. No allocation.
  bool restart_schedule() noexcept;
  /// How many times restart_schedule() restarted the schedule.
  int schedule_rounds() const noexcept { return rounds_; }

  // Ground truth.
  const Scene& scene() const noexcept { return scene_; }
  const kinematics::RobotDescription& true_description() const noexcept { return truth_; }
  const JointVector& true_arm(Side side) const noexcept { return arm_[idx(side)].q; }
  const JointVector& true_arm_velocity(Side side) const noexcept { return arm_[idx(side)].v; }
  double true_head() const noexcept { return head_.q; }
  double true_head_velocity() const noexcept { return head_.v; }
  /// True base -> frame pose of an arm (kinematics::ToolFrame: wrist, hand, gripper, camera).
  Eigen::Isometry3d true_pose(Side side, kinematics::ToolFrame frame) const noexcept;
  /// True base -> camera optical frame.
  Eigen::Isometry3d true_camera(CameraId c) const noexcept;
  /// The least distance between the two arms' centre lines (s1 -> e1 -> w1 -> fingertips) [m].
  /// Below twice RobotSim::arm_radius the arms touch: a Collision (kLink on kOtherArm, the side the
  /// faster moving arm's) at each onset. The arms pass through each other; nothing is pushed.
  double arm_clearance() const noexcept;
  int valve_count() const noexcept { return static_cast<int>(valves_.size()); }
  const ValveState& valve(int v) const noexcept { return valve_state_[v]; }
  ValveTruth valve_truth(int v, CameraId c) const noexcept;
  /// Every contact onset so far (capped at 4096 records; collision_count() keeps counting).
  const std::vector<Collision>& collisions() const noexcept { return collisions_; }
  int collision_count() const noexcept { return collision_count_; }

  /// Puts an arm at `q` at rest (set-up only: teleports, clamps to limits, resets contacts).
  void set_arm_position(Side side, const JointVector& q) noexcept;
  void set_head_position(double pan) noexcept;

  /// The render scene at the current true state (what render() draws).
  const RenderScene& render_scene();

 private:
  struct Joint7 {
    JointVector q = JointVector::Zero(), v = JointVector::Zero(), cmd = JointVector::Zero();
    double cmd_time = -1e9;
  };
  struct Joint1 {
    double q = 0.0, v = 0.0, cmd = 0.0, cmd_time = -1e9;
    bool has_target = false;
    double target = 0.0;
  };
  struct FlatValve {
    int panel = 0;
    Valve valve;
    Eigen::Isometry3d T_base_valve = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d T_valve_base = Eigen::Isometry3d::Identity();
  };

  static int idx(Side s) noexcept { return static_cast<int>(s); }
  void substep(double h) noexcept;
  void integrate_arm(int a, double h) noexcept;
  void integrate_head(double h) noexcept;
  void touch(int a) noexcept;
  void touch_arms() noexcept;
  void record(int a, GripperPart part, Obstacle o, int panel, int valve, double depth) noexcept;
  void run_operator() noexcept;
  void push_event(OperatorEvent::Kind kind, int command) noexcept;

  Scene scene_;
  kinematics::RobotDescription truth_;
  std::array<kinematics::Arm, 2> arms_;
  kinematics::Head head_model_;
  mutable std::array<kinematics::ArmData, 2> data_;
  GripperGeometry gripper_;
  std::uint64_t seed_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::mt19937_64 latency_rng_;
  std::normal_distribution<double> normal_latency_{0.0, 1.0};

  double time_ = 0.0;
  std::array<Joint7, 2> arm_;
  Joint1 head_;

  std::vector<FlatValve> valves_;
  std::vector<ValveState> valve_state_;
  std::vector<std::array<TouchState, 2>> touch_;
  // Which (arm, part, obstacle) contacts are ongoing, per valve and per panel: onsets only.
  std::vector<std::array<bool, 2 * kGripperParts * kObstacles>> valve_contact_;
  std::vector<std::array<bool, 2 * kGripperParts>> panel_contact_;
  std::vector<Eigen::Isometry3d> panel_inverse_;  ///< T_panel_base per panel
  bool arms_touching_ = false;
  double reach_ = 0.0;  ///< gripper endpoint -> farthest gripper point [m]
  std::vector<Collision> collisions_;
  int collision_count_ = 0;

  std::vector<CommandStatus> status_;
  int current_ = -1;                ///< schedule command whose valve is lit
  double schedule_origin_s_ = 0.0;  ///< the schedule's at_s count from here (restart_schedule)
  int rounds_ = 0;
  std::vector<OperatorEvent> events_;
  std::size_t events_read_ = 0;

  std::array<vision::CameraModel, kCameras> intrinsics_;
  std::array<std::unique_ptr<CameraRenderer>, kCameras> renderers_;
  RenderScene render_scene_;
  std::uint64_t frames_ = 0;
};

}  // namespace sim
