#pragma once
/// valved::SimBot: the simulator as a robot on DDS (valve-simbot), behaving as Baxter through its
/// ROS 2 bridge does (docs/dds-robot.md). The world is valved::SimBackend's (the daemon's
/// in-process simulator): this class only puts Baxter's topics around it.
///   - rt/robot/joint_states (sensor_msgs JointState_, CLOCK_REALTIME stamps), rt/robot/state
///     (AssemblyState_) and rt/robot/head/head_state (HeadState_) at publish_rate_hz;
///   - takes VELOCITY-mode JointCommand_ per limb (joints by name; other modes are counted and
///     ignored) and HeadPanCommand_ targets;
///   - an arm whose last command is older than hold_after_s holds its position; the world clamps
///     velocities per joint and stops joints at their limits;
///   - a simulated e-stop (estop_at_s, or once a wheel has turned estop_when_turning_deg): stopped,
///     not enabled, both arms and the head hold, until estop_for_s later the robot is released and
///     enabled again (as a person would do);
///   - faults a real bridge might deliver, for the daemon's safety tests: one NaN reading, one
///     reading with a joint jumped, or joint states silent for a while.
/// Its own thread; ground truth (valve angles, commands received) is for the verdict only.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "daemon/backends/daemon_clock.hpp"
#include "daemon/backends/sim/backend_sim.hpp"
#include "daemon/config/config.hpp"
#include "kinematics/robot_description.hpp"
#include "sim/scene.hpp"

namespace valved {

struct SimBotOptions {
  double publish_rate_hz = 100.0;  ///< joint states, robot state and head state [Hz]
  double hold_after_s = 0.2;       ///< Baxter's command timeout [s]
  double estop_at_s = -1.0;        ///< e-stop at this simbot time [s]; < 0: never
  double estop_for_s = -1.0;       ///< released and re-enabled this long after; < 0: stays stopped
  /// E-stop once a valve's wheel in this world has turned this far from where it stood at start
  /// (mid-turn, judged by the world) [deg]; < 0: never. Released estop_for_s later.
  double estop_when_turning_deg = -1.0;
  double nan_at_s = -1.0;     ///< one joint state with a NaN position at this time
  double jump_at_s = -1.0;    ///< one joint state with left_s0 0.5 rad off at this time
  double silent_at_s = -1.0;  ///< joint states stop at this time ...
  double silent_for_s = 0.0;  ///< ... for this long
  /// SCHED_FIFO priority of the robot's thread and the world's, tried (Baxter's own controller
  /// is real-time); 0: normal scheduling.
  int rt_priority = 60;
};

/// One limb's commands as the robot received them.
struct LimbRecord {
  std::uint64_t commands = 0;            ///< VELOCITY-mode commands taken
  std::uint64_t other_modes = 0;         ///< commands in another mode (ignored)
  std::uint64_t unknown_names = 0;       ///< commands naming a joint this limb does not have (ignored)
  std::uint64_t nonzero_while_held = 0;  ///< non-zero commands during an e-stop or after a fault injection
  kinematics::JointVector last = kinematics::JointVector::Zero();  ///< the last command [rad/s]
  double last_t = -1.0;                                            ///< when it came [s simbot time]
};

/// What the world says, for the verdict printed at exit.
struct SimBotReport {
  double time_s = 0.0;
  std::array<LimbRecord, 2> limbs;
  std::uint64_t head_commands = 0;
  std::uint64_t joint_states = 0;
  bool estopped = false;
  double estop_t = -1.0;    ///< when the e-stop was last pressed [s]; < 0: never
  double release_t = -1.0;  ///< when it was last released [s]; < 0: never
  /// With estop_when_turning_deg: the valve whose wheel set it off, and its angle then [deg].
  std::string estop_valve;
  double estop_valve_deg = 0.0;
  std::vector<std::pair<std::string, double>> valve_angles_deg;  ///< scene name -> wheel angle
  int collisions = 0;
  /// Each contact's onset: "12.34 s left left_finger rim left/b" (the world's collision records).
  std::vector<std::string> contacts;
  bool arms_at_rest = false;
  ScheduleProgress schedule;
  /// When a command that moves something came (a non-zero limb command, any head target) [s];
  /// the first kMaxMotionTimes of them.
  std::vector<double> motion_t;
};

inline constexpr std::size_t kMaxMotionTimes = 50000;

class SimBot {
 public:
  /// The world from config (robot model, cameras), scene and seed; DDS from config.dds and
  /// config.backend.topics. Throws what SimBackend and DdsParticipant throw.
  SimBot(const Config& config, const kinematics::RobotDescription& robot, const sim::Scene& scene,
         std::uint64_t seed, SimBotOptions options);
  ~SimBot();

  void start();
  void stop();

  /// The world (its cameras, for publishing images; the schedule's operator commands).
  SimBackend& world() noexcept { return *sim_; }
  /// Presses (true) or releases and re-enables (false) the e-stop now, besides estop_at_s. Any thread.
  void set_estop(bool pressed) noexcept;
  bool estop_pressed() const noexcept { return manual_estop_.load(); }
  const DaemonClock& clock() const noexcept { return clock_; }
  SimBotReport report() const;

 private:
  struct Dds;
  void run() noexcept;
  void set_priority() noexcept;
  void publish(double now) noexcept;
  void take_commands(double now) noexcept;
  void apply(double now) noexcept;
  bool estopped(double now) const noexcept;
  void watch_turn(double now) noexcept;
  void note_estop(double now) noexcept;

  DaemonClock clock_;
  sim::Scene scene_;
  SimBotOptions options_;
  std::unique_ptr<SimBackend> sim_;
  std::unique_ptr<Dds> dds_;
  double head_vmax_;

  mutable std::mutex mutex_;  // the records: the thread and report()
  std::array<LimbRecord, 2> limbs_;
  std::uint64_t head_commands_ = 0;
  std::uint64_t joint_states_ = 0;
  std::vector<double> motion_t_;
  double head_target_ = 0.0;
  double head_speed_ratio_ = 0.0;
  bool has_head_target_ = false;
  bool nan_sent_ = false, jump_sent_ = false;
  RobotSample last_sample_;

  std::vector<double> start_angle_rad_;  // each valve's wheel at start (estop_when_turning_deg)
  std::atomic<double> turn_estop_t_{-1.0};
  std::string turn_estop_valve_;              // under mutex_
  double turn_estop_deg_ = 0.0;               // under mutex_
  bool was_held_ = false;                     // the robot thread's own
  double estop_t_ = -1.0, release_t_ = -1.0;  // under mutex_

  std::atomic<bool> manual_estop_{false};
  std::atomic<bool> ever_estopped_{false};  // the button reads RELEASED once it was pressed
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// The report as one JSON object (the verdict valve-simbot prints and writes); motion_t only
/// with with_motion.
std::string to_json(const SimBotReport& r, bool with_motion = false);

}  // namespace valved
