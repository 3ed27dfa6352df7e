#pragma once
/// valved::Daemon: the real-time daemon around the one control core. Threads, in the order
/// they start and the reverse order they stop:
///   - the robot backend's own (the simulator's world thread);
///   - one vision thread per active camera (normal priority): grab -> CameraPipeline::process
///     -> the camera's rt::LatestValue; cameras the current state does not need are not grabbed
///     (Baxter streams two cameras at most);
///   - the control thread (rt::PeriodicThread at control.period_s, RtSetup from the rt config):
///     newest reading and observations in, at most one command (DDS first, then the backend's
///     operator), fsm::ControlCore::tick, velocities out; status snapshots and events leave
///     through wait-free boxes and queues. It never allocates, locks, prints or writes a file;
///   - the status thread (low priority): progress lines, sd_notify STATUS and WATCHDOG (the
///     latter only while the control thread makes healthy progress), the demo's end;
///   - the DDS endpoint's thread, fed from the same snapshots and events.
/// On stop the control thread commands zero velocity on its next cycle (within one period) and
/// exits; then the vision threads, the backend, the status thread and DDS stop, in that order.

#include <array>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "daemon/backends/backend_camera.hpp"
#include "daemon/backends/backend_robot.hpp"
#include "daemon/backends/daemon_clock.hpp"
#include "daemon/config/config.hpp"
#include "daemon/dds/status_event.hpp"
#include "daemon/dds/status_snapshot.hpp"
#include "daemon/drivers/daemon_valve_names.hpp"
#include "daemon/drivers/schedule_progress.hpp"
#include "kinematics/robot_description.hpp"
#include "rt/loop_stats.hpp"

namespace valved {

class DriverShell;

/// The hardware the daemon drives.
struct DaemonBackends {
  std::unique_ptr<RobotBackend> robot;
  std::array<std::unique_ptr<CameraBackend>, 3> cameras;  ///< head, left hand, right hand; null: inactive
};

/// Called on the control thread at the end of every cycle (tests: allocation counting). Must be
/// noexcept and RT-safe.
struct ControlHook {
  void (*function)(void* context, std::uint64_t cycle) noexcept = nullptr;
  void* context = nullptr;
};

struct DaemonOptions {
  bool dds = true;                ///< run the DDS endpoint
  bool print = true;              ///< the status thread prints progress lines to `out`
  std::FILE* out = stdout;        ///< where progress goes
  double progress_every_s = 5.0;  ///< a progress line at least this often (wall) besides events
  std::string frames_dir;         ///< save annotated frames here (empty: none)
  double frames_every_s = 1.0;    ///< per camera, wall seconds between saved frames
  int max_frames = 400;           ///< cap on saved frames
  bool demo = false;              ///< finish once the schedule is over (needs schedule_progress)
  bool loop_schedule = false;     ///< the backend replays the schedule: the demo runs to max_wall_s
  std::function<ScheduleProgress()> schedule_progress;  ///< ground truth for the demo (status thread)
  double max_wall_s = 0.0;                              ///< finish after this long (0: run until stopped)
  ControlHook hook;                                     ///< see ControlHook
};

/// What the daemon did, after stop().
struct DaemonReport {
  bool finished_by_demo = false;  ///< the schedule was over
  bool timed_out = false;         ///< max_wall_s passed
  ScheduleProgress progress;      ///< last schedule progress (demo)
  int jobs_succeeded = 0;         ///< the control core's own verdicts
  int jobs_failed = 0;
  int transitions = 0;
  std::uint64_t events_dropped = 0;
  RobotCommandSample last_command;  ///< the control thread's last command (zero after stop)
  std::uint64_t control_cycles = 0;
  rt::LoopSummary loop;                                   ///< the control loop's timing
  std::string rt_outcome;                                 ///< RtOutcome::describe()
  std::array<std::uint64_t, 3> frames{};                  ///< processed per camera
  std::array<bool, 3> vision_died{};                      ///< a vision thread ended on an exception
  std::array<VisionLatencySnapshot, 3> vision_latency{};  ///< capture -> first use, per camera
  std::array<std::string, 3> camera_counters;             ///< CameraBackend::counters(), per camera
  std::string frames_dir;                                 ///< where annotated frames went ("" if none)
  int frames_saved = 0;
};

class Daemon {
 public:
  /// Builds the control core, pipelines and (with options.dds) the DDS endpoint. Throws
  /// ConfigError / DdsError / std::runtime_error on bad set-up. The clock must outlive it.
  Daemon(const Config& config, const kinematics::RobotDescription& nominal, ValveNames names,
         DaemonBackends backends, const DaemonClock& clock, DaemonOptions options);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  /// Starts every thread; returns when the control loop runs. Throws std::runtime_error when
  /// rt.policy is enforce and the real-time set-up was refused (nothing is left running).
  void start();
  /// Asks for an orderly stop. Any thread; async-signal-safe.
  void request_stop() noexcept;
  /// The demo is over, max_wall_s passed, or the control loop exited.
  bool finished() const noexcept;
  /// Zero velocity, threads stopped in order. Idempotent. Returns the report.
  DaemonReport stop();

  /// The newest status snapshot the status thread saw (observers, tests). Locks.
  StatusSnapshot latest_status() const;
  /// Every event the status thread saw so far (observers, tests). Locks.
  std::vector<Event> events() const;
  /// The robot backend (tests).
  RobotBackend& robot() noexcept;
  /// The control core and camera pipelines it drives (tests; read only while stopped).
  const DriverShell& shell() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace valved
