#pragma once
/// valved::RobotBackend: the robot as the control thread sees it (ros2_control's hardware
/// interface, reduced to what the procedure needs): read the newest joint state with its time
/// stamp, command joint and head velocities. Both are wait-free so the control thread never
/// blocks on the hardware side. A backend may also act for the operator (the simulator's
/// schedule) and, with the simulator only, light or darken a valve.

#include <array>
#include <cstdint>

#include "fsm/inputs.hpp"
#include "kinematics/types.hpp"

namespace valved {

/// Whether the robot takes commands (Baxter's /robot/state). Anything but kReady is a fault
/// that pauses the job; the simulator is always ready.
enum class RobotCondition : std::uint8_t {
  kReady,     ///< enabled, not stopped, no error
  kDisabled,  ///< motors off (or no state heard yet)
  kEstop,     ///< stopped: the e-stop (or another stop source)
  kError,     ///< the robot reports an error
};

/// "robot_disabled", "robot_estop", "robot_error" (the status fault's name); "" for kReady.
inline const char* fault_name(RobotCondition c) noexcept {
  switch (c) {
    case RobotCondition::kReady:
      return "";
    case RobotCondition::kDisabled:
      return "robot_disabled";
    case RobotCondition::kEstop:
      return "robot_estop";
    case RobotCondition::kError:
      return "robot_error";
  }
  return "robot_error";
}

/// The robot's joint state at one instant, on the DaemonClock.
struct RobotSample {
  bool valid = false;
  /// The backend refused this reading (a joint missing, or a jump beyond a joint's speed since
  /// the last one): the control core faults robot_reading_bad and does not use it.
  bool rejected = false;
  RobotCondition condition = RobotCondition::kReady;
  double stamp_t = 0.0;  ///< when it was measured [s]
  std::array<kinematics::JointVector, 2> q{kinematics::JointVector::Zero(),
                                           kinematics::JointVector::Zero()};  ///< by Side [rad]
  std::array<kinematics::JointVector, 2> qdot{kinematics::JointVector::Zero(),
                                              kinematics::JointVector::Zero()};  ///< [rad/s]
  double head_pan = 0.0;                                                         ///< [rad]
};

/// Velocities the control thread commands each tick.
struct RobotCommandSample {
  std::array<kinematics::JointVector, 2> qdot{kinematics::JointVector::Zero(),
                                              kinematics::JointVector::Zero()};  ///< by Side [rad/s]
  double head_velocity = 0.0;                                                    ///< [rad/s]

  /// Largest |velocity| in the command [rad/s]. RT-safe.
  double max_abs() const noexcept {
    double m = head_velocity < 0 ? -head_velocity : head_velocity;
    for (const auto& v : qdot) m = v.cwiseAbs().maxCoeff() > m ? v.cwiseAbs().maxCoeff() : m;
    return m;
  }
};

class RobotBackend {
 public:
  virtual ~RobotBackend() = default;

  /// Starts the backend's own threads (set-up time; may throw).
  virtual void start() {}
  /// Stops them (idempotent); the robot is left commanded to zero velocity.
  virtual void stop() {}

  /// Copies the newest joint state into out; false when none arrived yet. RT-safe, wait-free.
  virtual bool read(RobotSample& out) noexcept = 0;
  /// Commands velocities (they hold until the next command). RT-safe, wait-free.
  virtual void command(const RobotCommandSample& command) noexcept = 0;

  /// The next operator command the backend produced (the simulator's schedule); false: none.
  /// RT-safe, wait-free.
  virtual bool poll_operator(fsm::Command& /*out*/) noexcept { return false; }
  /// Lights or darkens a valve by its flat index (simulator only); false if unsupported or the
  /// request queue is full. RT-safe, wait-free.
  virtual bool set_valve_lit(int /*flat_valve*/, bool /*lit*/) noexcept { return false; }
  /// True for the simulator (light and darken allowed).
  virtual bool simulator() const noexcept { return false; }
};

}  // namespace valved
