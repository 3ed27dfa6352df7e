#pragma once
/// valved::SimBackend: the simulator as the daemon's robot and cameras. It owns a sim::World
/// and a thread that advances it with the DaemonClock (real time, or faster with
/// backend.time_scale) at a fine step, takes the control thread's newest velocity command from a
/// wait-free latest-value box and publishes joint readings through another: the control thread
/// never locks. Cameras render from the world under the backend's own mutex (held by the sim
/// thread and camera threads only, just long enough to copy the scene), then draw outside it.
/// The operator schedule's "valve lit" events become fsm::Command kTarget, as in LockstepRunner.

#include <array>
#include <atomic>
#include <memory>
#include <mutex>
#include <thread>

#include "daemon/backends/backend_camera.hpp"
#include "daemon/backends/backend_robot.hpp"
#include "daemon/backends/daemon_clock.hpp"
#include "daemon/config/config.hpp"
#include "daemon/drivers/schedule_progress.hpp"
#include "fsm/camera_observation.hpp"
#include "kinematics/robot_description.hpp"
#include "rt/latest_value.hpp"
#include "rt/nothrow_copy.hpp"
#include "rt/spsc_queue.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace valved {

class SimBackend final : public RobotBackend {
 public:
  /// `nominal` is the controller's model (the world perturbs it as the scene says). The clock
  /// must outlive the backend. Throws what sim::World throws on a bad scene.
  SimBackend(const Config& config, const kinematics::RobotDescription& nominal, const sim::Scene& scene,
             std::uint64_t seed, const DaemonClock& clock);
  ~SimBackend() override;

  void start() override;
  void stop() override;
  bool read(RobotSample& out) noexcept override;
  void command(const RobotCommandSample& command) noexcept override;
  bool poll_operator(fsm::Command& out) noexcept override;
  bool set_valve_lit(int flat_valve, bool lit) noexcept override;
  bool simulator() const noexcept override { return true; }

  /// A camera rendering from this world at its configured fps (daemon time). The backend must
  /// outlive it; one thread per camera.
  std::unique_ptr<CameraBackend> camera(fsm::CameraId id);

  /// Plays the scene's schedule again, from the time it is over, for as long as the backend runs
  /// (soak runs). Call before start().
  void loop_schedule(bool on) noexcept { loop_schedule_ = on; }
  /// Ground truth of the schedule, summed over every round (locks the world: not for the control
  /// thread).
  ScheduleProgress schedule_progress() const;
  /// The last velocity command the world received, and how many it received.
  RobotCommandSample last_applied(std::uint64_t* count = nullptr) const;
  /// The world under the lock, for tests that inspect the truth.
  template <class F>
  auto with_world(F&& f) const {
    std::lock_guard lock(mutex_);
    return f(*world_);
  }

 private:
  class Camera;
  void run() noexcept;
  struct LitRequest {
    int valve = 0;
    bool lit = false;
  };

  const DaemonClock& clock_;
  sim::Scene scene_;
  std::array<CameraConfig, 3> cameras_;
  mutable std::mutex mutex_;  // the world: sim thread and camera threads, never the control thread
  std::unique_ptr<sim::World> world_;
  RobotCommandSample applied_;
  std::uint64_t applied_count_ = 0;
  std::uint64_t frame_counter_ = 0;
  std::uint64_t seed_;

  rt::LatestValue<rt::NothrowCopy<RobotSample>> readings_;         // sim thread -> control thread
  rt::LatestValue<rt::NothrowCopy<RobotCommandSample>> commands_;  // control thread -> sim thread
  rt::SpscQueue<fsm::Command, 64> operator_;                       // sim thread -> control thread
  rt::SpscQueue<LitRequest, 64> lit_requests_;                     // control thread -> sim thread
  std::uint32_t next_command_id_ = 0;
  bool loop_schedule_ = false;
  ScheduleProgress finished_rounds_;  // the rounds before the world's current one (under mutex_)

  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace valved
