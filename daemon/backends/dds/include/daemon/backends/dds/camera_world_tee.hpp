#pragma once
/// valved::CameraWorldTee: a stand-in until the cameras come over DDS. The robot is `robot` (the
/// DDS backend: joint states from it, commands to it), and a second simulator world in this
/// process, `camera_world`, takes the very same commands open-loop so that its rendered cameras
/// (cameras.*.device: sim) look where the robot process's world looks. The two worlds share the
/// scene, seed and dynamics; the camera world is also pulled toward the robot's joint readings, so
/// they agree to within the readings' noise and age, not exactly. read() never comes from the
/// camera world: only images do.
/// RT-safe as the two backends are (two wait-free writes per command).

#include <memory>
#include <thread>

#include "daemon/backends/backend_robot.hpp"
#include "daemon/backends/sim/backend_sim.hpp"
#include "rt/rt_setup.hpp"

namespace valved {

class CameraWorldTee final : public RobotBackend {
 public:
  /// camera_world must outlive the tee (its cameras are the daemon's).
  CameraWorldTee(std::unique_ptr<RobotBackend> robot, SimBackend& camera_world, int rt_priority = 0)
      : robot_(std::move(robot)), camera_world_(camera_world), rt_priority_(rt_priority) {}

  /// rt_priority > 0: the camera world's thread is started SCHED_FIFO at it (tried), so a busy
  /// machine does not make it skip commands the robot's world applied.
  void start() override {
    std::thread([this] {
      if (rt_priority_ > 0) {
        rt::RtPolicy policy;
        policy.priority = rt_priority_;
        policy.lock_memory = false;
        try {
          (void)rt::RtSetup(policy).apply_to_current_thread();
        } catch (...) {
        }
      }
      camera_world_.start();  // its thread inherits this one's scheduling
    }).join();
    robot_->start();
  }
  void stop() override {
    robot_->stop();
    camera_world_.stop();
  }
  bool read(RobotSample& out) noexcept override { return robot_->read(out); }
  /// The command to the robot; to the camera world the same, plus a gentle pull (kFollowGain)
  /// toward the robot's reading (extrapolated to the camera world's stamp), so that stalls of
  /// either process do not let the two worlds drift apart. The pull never resets the world's
  /// contacts the way setting its joints would.
  void command(const RobotCommandSample& command) noexcept override {
    robot_->command(command);
    RobotCommandSample c = command;
    if (robot_->read(robot_reading_) && robot_reading_.valid && !robot_reading_.rejected &&
        camera_world_.read(world_reading_) && world_reading_.valid) {
      const double lead = world_reading_.stamp_t - robot_reading_.stamp_t;
      for (std::size_t s = 0; s < 2; ++s) {
        const kinematics::JointVector q = robot_reading_.q[s] + robot_reading_.qdot[s] * lead;
        c.qdot[s] += kFollowGain * (q - world_reading_.q[s]);
      }
      c.head_velocity += kFollowGain * (robot_reading_.head_pan - world_reading_.head_pan);
    }
    camera_world_.command(c);
  }
  /// Lights the camera world's valve (what the daemon's cameras see); the robot's world is its own.
  bool set_valve_lit(int flat_valve, bool lit) noexcept override {
    return camera_world_.set_valve_lit(flat_valve, lit);
  }

  RobotBackend& robot() noexcept { return *robot_; }

 private:
  static constexpr double kFollowGain = 8.0;  ///< [1/s]: an eighth of a second to close a gap

  std::unique_ptr<RobotBackend> robot_;
  SimBackend& camera_world_;
  RobotSample robot_reading_, world_reading_;  // the control thread's, as command() runs there
  int rt_priority_;
};

}  // namespace valved
