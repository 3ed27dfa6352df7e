#pragma once
/// valved::LockstepRunner: the control core driven in simulated time. The simulator renders each
/// camera the procedure needs at its frame rate of simulated time, vision runs on those frames,
/// each result reaches the core the scene's drawn camera latency after its capture (as it would
/// through a camera's transport and a vision thread), and the core ticks every control period,
/// through the same DriverShell as the daemon; nothing waits on a wall clock, so a
/// trial runs as fast as the machine computes. The controller only ever sees what a robot would
/// give it (joint readings, frames, operator commands); the runner alone reads the ground truth,
/// to judge the trial.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "daemon/config/config.hpp"
#include "daemon/drivers/lockstep/camera_faults.hpp"
#include "fsm/control_core.hpp"
#include "kinematics/robot_description.hpp"
#include "sim/scene.hpp"
#include "sim/trial.hpp"

namespace valved {

class DriverShell;

/// How one operator command ended.
struct CommandOutcome {
  int command = 0;        ///< index into the scene's schedule
  std::string valve;      ///< "panel/valve"
  std::string direction;  ///< "cw" / "ccw"
  double angle_deg = 0.0;
  bool success = false;
  std::string reason;              ///< empty on success; else the judge's or the machine's words
  std::string arm;                 ///< "left" / "right" / ""
  bool estimated = false;          ///< a filtered estimate was made (the errors below are set)
  double position_error_mm = 0.0;  ///< filtered estimate vs truth, in the camera frame
  double normal_error_deg = 0.0;
  double base_position_error_mm = 0.0;  ///< the same in the base frame (includes model errors)
  double turned_deg = 0.0;
  bool entered = false;  ///< the fingertips went past the wheel's front (the entry_ figures are set)
  double entry_offset_mm =
      0.0;  ///< truth, from there to Turn's start: the tips' largest distance off the axis
  double entry_tilt_deg = 0.0;        ///< and the largest angle between the gripper's axis and the wheel's
  int collisions = 0;                 ///< contact onsets since the judgement before (either arm, any state)
  bool collision_after_turn = false;  ///< the first of them came after the wheel was turned
  std::string first_collision;        ///< "t=.. left_finger/spoke" when there was one
  double finished_s = 0.0;            ///< simulated time when it was judged
};

struct TrialResult {
  std::vector<CommandOutcome> commands;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  bool all_succeeded = false;
  std::uint64_t ticks = 0;
  std::uint64_t frames = 0;
  double arm_clearance_m = 0.0;  ///< the least distance between the arms' centre lines (sim::World)
  int collisions = 0;            ///< contact onsets over the whole run, either arm
  bool first_collision_after_turn = false;  ///< the run's first contact came after its wheel was turned
  std::vector<double> vision_latency_s;     ///< capture -> the tick that used it, per result used [s]
  /// Commands to the robot beyond its limits, per kind (a command counts once per joint broken):
  /// a joint speed above the model's velocity limit, a change of speed above the core's
  /// joint_accel_limit in one period, a position that one period of the command takes past a
  /// joint's limit. The fault matrix's "unsafe commands": must be 0.
  struct Unsafe {
    int speed = 0, accel = 0, position = 0;
    int total() const noexcept { return speed + accel + position; }
  } unsafe;
  std::uint64_t frames_faulted = 0;  ///< frames RunOptions::camera_faults dropped or spoiled
};

struct RunOptions {
  double max_sim_time_s = 600.0;  ///< give up after this much simulated time
  bool stop_when_done = true;     ///< end once every schedule command is judged
  bool vision_latency = true;     ///< delay results by the scene's camera latency (false: the same tick)
  CameraFaults camera_faults;     ///< what goes wrong with the frames (none by default)
  /// Keep every used result's latency in TrialResult::vision_latency_s: one double per result, the
  /// one record that grows with the run's length (a soak turns it off to see the heap flat).
  bool record_vision_latency = true;
  /// Called on every state transition (not on the control path: the runner is not real-time).
  std::function<void(double t, const fsm::Transition&, const fsm::ControlCore&)> on_transition;
  /// Called for every rendered frame with the camera index (0 head, 1 left, 2 right).
  std::function<void(double t, int camera, const cv::Mat& bgr, const fsm::CameraObservation&)> on_frame;
  /// Called after every control tick with what the core computed (plots of a trial's trace).
  std::function<void(double t, const fsm::CoreOutputs&, const fsm::ControlCore&)> on_tick;
  /// Called for every hand-camera pose result while a job runs: the estimated and the true wheel
  /// centre in the true camera's frame [m], and the normal's error [rad] (truth: plots only).
  std::function<void(double t, const Eigen::Vector3d& p_est_cam, const Eigen::Vector3d& p_true_cam,
                     double normal_error_rad)>
      on_estimate;
  /// Called when a command has been judged.
  std::function<void(const CommandOutcome&)> on_outcome;
  /// Ground truth at the steps that touch the wheel (entering Approach, Turn, Retract): the
  /// gripper in the wheel's frame and the fingers' angle to the spokes, for diagnosing failures.
  std::function<void(double t, const std::string& line)> on_diagnostic;
};

class LockstepRunner {
 public:
  /// `nominal` is the controller's model; the simulator perturbs it as the scene says.
  LockstepRunner(const Config& config, const kinematics::RobotDescription& nominal, const sim::Scene& scene,
                 std::uint64_t seed);
  ~LockstepRunner();
  LockstepRunner(const LockstepRunner&) = delete;
  LockstepRunner& operator=(const LockstepRunner&) = delete;

  TrialResult run(const RunOptions& options);
  /// The control core and camera pipelines it drives.
  const DriverShell& shell() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace valved
