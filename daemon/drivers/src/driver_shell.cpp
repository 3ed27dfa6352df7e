#include "daemon/drivers/driver_shell.hpp"

#include "daemon/config/core_params.hpp"

namespace valved {

namespace {

fsm::CoreParams with_valves(fsm::CoreParams p, const fsm::ValveLayout& valves) noexcept {
  p.machine.valves = valves;
  return p;
}

}  // namespace

DriverShell::DriverShell(const Config& c, const kinematics::RobotDescription& nominal, Planning planning)
    : DriverShell(c, nominal, to_core_params(c).machine.valves, planning) {}

DriverShell::DriverShell(const Config& c, const kinematics::RobotDescription& nominal,
                         const fsm::ValveLayout& valves, Planning planning)
    : left_(nominal.arm(kinematics::Side::kLeft)),
      right_(nominal.arm(kinematics::Side::kRight)),
      head_(nominal.head),
      planner_(planning == Planning::kThread
                   ? std::make_unique<PlannerThread>(left_, right_, to_core_params(c))
                   : nullptr),
      core_(left_, right_, head_, with_valves(to_core_params(c), valves), planner_.get()),
      pipelines_{CameraPipeline(c.cameras.head, c.vision, c.procedure, true),
                 CameraPipeline(c.cameras.left_hand, c.vision, c.procedure),
                 CameraPipeline(c.cameras.right_hand, c.vision, c.procedure)} {}

void DriverShell::start_planner() {
  if (planner_) planner_->start();
}

void DriverShell::stop_planner() noexcept {
  if (planner_) planner_->stop();
}

bool DriverShell::camera_needed(int c) const noexcept {
  const fsm::Machine& m = core_.machine();
  const fsm::State s = m.state();
  if (c == 0) return s == fsm::State::kHeadSearch;
  if (!m.has_job() && s != fsm::State::kWait) return false;
  if (c != 1 + static_cast<int>(m.active_arm())) return false;
  return s != fsm::State::kHeadSearch && s != fsm::State::kIdle && s != fsm::State::kFault;
}

std::uint8_t DriverShell::camera_mask() const noexcept {
  std::uint8_t mask = 0;
  for (int c = 0; c < fsm::kCameras; ++c)
    if (camera_needed(c)) mask = static_cast<std::uint8_t>(mask | (1u << c));
  return mask;
}

fsm::Command target_command(fsm::ValveId valve, kinematics::Direction direction, double angle_rad) noexcept {
  fsm::Command c;
  c.kind = fsm::CommandKind::kTarget;
  c.job_count = 1;
  c.jobs[0].valve = valve;
  c.jobs[0].direction = direction;
  c.jobs[0].angle_rad = angle_rad;
  return c;
}

bool to_core_command(const Command& c, const ValveNames& names, fsm::Command& out) noexcept {
  out = {};
  switch (c.kind) {
    case CommandKind::kTarget:
      out.kind = fsm::CommandKind::kTarget;
      for (std::size_t i = 0; i < c.target_count && out.job_count < fsm::Command::kMaxJobs; ++i) {
        const auto id = names.find(c.targets[i].valve.view());
        if (!id) continue;  // the DDS rules already rejected unknown names
        fsm::Job& j = out.jobs[static_cast<std::size_t>(out.job_count++)];
        j.valve = *id;
        j.direction = c.targets[i].direction;
        j.angle_rad = c.targets[i].angle_rad;
      }
      return out.job_count > 0;
    case CommandKind::kPause:
      out.kind = fsm::CommandKind::kPause;
      return true;
    case CommandKind::kResume:
      out.kind = fsm::CommandKind::kResume;
      return true;
    case CommandKind::kAbort:
      out.kind = fsm::CommandKind::kAbort;
      return true;
    case CommandKind::kStop:
      out.kind = fsm::CommandKind::kStop;
      return true;
    case CommandKind::kLight:
    case CommandKind::kDarken:
      return false;
  }
  return false;
}

}  // namespace valved
