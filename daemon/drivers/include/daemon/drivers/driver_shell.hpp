#pragma once
/// valved::DriverShell: the one piece every driver of the control core is built around (the
/// real-time daemon, the lock-step runner behind valve-eval, the bench's trial recording). It
/// builds the control core from the config and the nominal robot model, builds each camera's
/// pipeline with that camera's parameters (the head's identification-only tolerance, the hand
/// cameras' rim refinement), says which cameras the machine's state needs, and turns operator
/// commands into the core's. A driver only moves data: readings and frames in, velocities out.
/// Not thread-safe: the core belongs to the control thread, pipeline(c) to camera c's thread.
/// Planning::kThread gives the core a PlannerThread (the daemon's), started by start_planner();
/// Planning::kInline plans in the tick that asks (lock-step: deterministic trials).

#include <array>
#include <cstdint>
#include <memory>

#include "daemon/config/config.hpp"
#include "daemon/dds/operator_command.hpp"
#include "daemon/drivers/camera_pipeline.hpp"
#include "daemon/drivers/daemon_valve_names.hpp"
#include "daemon/drivers/planner_thread.hpp"
#include "fsm/control_core.hpp"
#include "kinematics/arm.hpp"
#include "kinematics/head.hpp"
#include "kinematics/robot_description.hpp"

namespace valved {

enum class Planning { kInline, kThread };

class DriverShell {
 public:
  /// The machine takes the jobs of `valves` (the scene's panels, or the operator's names).
  DriverShell(const Config& config, const kinematics::RobotDescription& nominal,
              const fsm::ValveLayout& valves, Planning planning = Planning::kInline);
  /// ... of the config's procedure.panels and valves_per_panel (a real robot's).
  DriverShell(const Config& config, const kinematics::RobotDescription& nominal,
              Planning planning = Planning::kInline);
  DriverShell(const DriverShell&) = delete;
  DriverShell& operator=(const DriverShell&) = delete;

  fsm::ControlCore& core() noexcept { return core_; }
  const fsm::ControlCore& core() const noexcept { return core_; }
  /// Camera c's pipeline (fsm::CameraId order: head, left hand, right hand).
  CameraPipeline& pipeline(int c) noexcept { return pipelines_[static_cast<std::size_t>(c)]; }
  const CameraPipeline& pipeline(int c) const noexcept { return pipelines_[static_cast<std::size_t>(c)]; }
  /// The controller's (nominal) arm model of a side.
  const kinematics::Arm& arm(kinematics::Side side) const noexcept {
    return side == kinematics::Side::kLeft ? left_ : right_;
  }

  /// Starts the planner thread (Planning::kThread; nothing otherwise). Call it once the process's
  /// CPU affinity is set, so the thread inherits it.
  void start_planner();
  /// Joins the planner thread once the control thread no longer ticks the core.
  void stop_planner() noexcept;
  /// The planner thread, or null with Planning::kInline.
  const PlannerThread* planner() const noexcept { return planner_.get(); }

  /// Whether camera c is worth grabbing in the machine's current state: the head camera in Head
  /// Search, the active arm's hand camera while a job (or T_wait) needs it. RT-safe.
  bool camera_needed(int c) const noexcept;
  /// camera_needed() of every camera as a bit mask (bit c). RT-safe.
  std::uint8_t camera_mask() const noexcept;

 private:
  kinematics::Arm left_, right_;
  kinematics::Head head_;
  std::unique_ptr<PlannerThread> planner_;  ///< before core_: it outlives the core's use of it
  fsm::ControlCore core_;
  std::array<CameraPipeline, fsm::kCameras> pipelines_;
};

/// The core's command for one target valve (the simulator's operator lighting one). RT-safe.
fsm::Command target_command(fsm::ValveId valve, kinematics::Direction direction, double angle_rad) noexcept;

/// An operator's DDS command as the core takes it; false when it is not for the core (light and
/// darken go to the backend) or names no known valve. `out.id` is left for the driver. RT-safe.
bool to_core_command(const Command& command, const ValveNames& names, fsm::Command& out) noexcept;

}  // namespace valved
