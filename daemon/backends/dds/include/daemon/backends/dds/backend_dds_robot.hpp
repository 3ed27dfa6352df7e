#pragma once
/// valved::DdsRobotBackend (backend.kind: dds): Baxter over DDS, as its ROS 2 bridge publishes it
/// (docs/dds-robot.md). Its own thread (tries SCHED_FIFO 10 below rt.priority: a late joint state
/// is a stale one; off the control CPU with rt.isolate)
/// takes rt/robot/joint_states, rt/robot/head/head_state and rt/robot/state, and writes each new
/// command of the control thread as one VELOCITY-mode JointCommand_ per limb and a head pan
/// target. The control thread only touches two wait-free boxes (read(), command()).
///
/// Safety on this side of the wire, whatever the control thread asks:
///   - a joint state older than kStalePeriods control periods, rejected, or not heard yet: the
///     limbs are commanded zero; after a rejected reading the next ones are marked rejected for
///     kStalePeriods periods too, so the control thread sees it whenever it reads;
///   - a robot that is not ready (disabled, e-stopped, in error): zero, and the sample says so;
///   - stop() (and the destructor) writes a last zero command on both limbs.
/// Baxter itself holds an arm whose last command is older than 0.2 s.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include "daemon/backends/backend_robot.hpp"
#include "daemon/backends/daemon_clock.hpp"
#include "daemon/backends/dds/joint_state_check.hpp"
#include "daemon/config/config.hpp"
#include "kinematics/robot_description.hpp"
#include "rt/latest_value.hpp"
#include "rt/nothrow_copy.hpp"

namespace valved {

/// What the backend's thread counted (any thread may read it).
struct DdsRobotStats {
  std::uint64_t joint_states = 0;  ///< samples taken from rt/robot/joint_states
  std::array<std::uint64_t, static_cast<int>(JointStateVerdict::kCount)>
      verdicts{};                      ///< by JointStateVerdict
  std::uint64_t commands_written = 0;  ///< limb command pairs written
  std::uint64_t zero_for_stale = 0;    ///< of those, zeros because the reading was stale or rejected
  std::uint64_t zero_for_robot = 0;    ///< of those, zeros because the robot was not ready
  std::uint64_t head_commands = 0;
  std::uint64_t robot_states = 0;  ///< samples taken from rt/robot/state
  RobotCondition condition = RobotCondition::kDisabled;
  bool head_pan_enabled = false;  ///< HeadState_.isPanEnabled, last heard
};

class DdsRobotBackend final : public RobotBackend {
 public:
  /// A reading older than this many control periods makes the limbs' commands zero.
  static constexpr int kStalePeriods = 3;

  /// Creates the participant (config.dds, the loopback XML unless CYCLONEDDS_URI is set), the
  /// topics of config.backend.topics, readers and writers. Throws DdsError. The clock must
  /// outlive the backend.
  DdsRobotBackend(const Config& config, const kinematics::RobotDescription& robot, const DaemonClock& clock);
  ~DdsRobotBackend() override;

  void start() override;
  void stop() override;
  bool read(RobotSample& out) noexcept override;
  void command(const RobotCommandSample& command) noexcept override;

  DdsRobotStats stats() const noexcept;

 private:
  struct Dds;  // Cyclone entities and preallocated samples: only the thread touches them
  void run() noexcept;
  void take_inputs(double now) noexcept;
  void write_command(const RobotCommandSample& c, double now) noexcept;

  const DaemonClock& clock_;
  double period_s_;
  double head_vmax_;
  int rt_priority_;
  std::unique_ptr<Dds> dds_;
  JointStateCheck check_;
  RobotSample newest_;  // the thread's newest sample, accepted or not
  bool head_moving_ = false;
  double rejected_until_ = -1.0;  // samples stay rejected until then after a bad one [s]

  rt::LatestValue<rt::NothrowCopy<RobotSample>> readings_;         // thread -> control thread
  rt::LatestValue<rt::NothrowCopy<RobotCommandSample>> commands_;  // control thread -> thread

  // Counters the thread writes and stats() reads.
  std::atomic<std::uint64_t> joint_states_{0}, commands_written_{0}, zero_for_stale_{0}, zero_for_robot_{0},
      head_commands_{0}, robot_states_{0};
  std::array<std::atomic<std::uint64_t>, static_cast<int>(JointStateVerdict::kCount)> verdicts_{};
  std::atomic<std::uint8_t> condition_{static_cast<std::uint8_t>(RobotCondition::kDisabled)};
  std::atomic<bool> head_pan_enabled_{false};

  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace valved
