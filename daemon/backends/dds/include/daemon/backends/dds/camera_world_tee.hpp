#pragma once
/// valved::CameraWorldTee: a stand-in until the cameras come over DDS. The robot is `robot` (the
/// DDS backend: joint states from it, commands to it), and a second simulator world in this
/// process, `camera_world`, takes the very same commands open-loop so that its rendered cameras
/// (cameras.*.device: sim) look where the robot process's world looks. The two worlds share the
/// scene, seed and dynamics but not their clocks' origin, so they agree to within the commands'
/// delivery jitter, not exactly. read() never comes from the camera world: only images do.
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
  void command(const RobotCommandSample& command) noexcept override {
    robot_->command(command);
    camera_world_.command(command);
  }
  /// Lights the camera world's valve (what the daemon's cameras see); the robot's world is its own.
  bool set_valve_lit(int flat_valve, bool lit) noexcept override {
    return camera_world_.set_valve_lit(flat_valve, lit);
  }

  RobotBackend& robot() noexcept { return *robot_; }

 private:
  std::unique_ptr<RobotBackend> robot_;
  SimBackend& camera_world_;
  int rt_priority_;
};

}  // namespace valved
