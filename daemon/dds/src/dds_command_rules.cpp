#include "daemon/dds/dds_command_rules.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

namespace valved {
namespace {

std::string normalized(std::string_view state) {
  std::string s;
  for (char c : state) {
    if (c != '_' && c != ' ' && c != '-')
      s.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  }
  return s;
}

bool known(const CommandRules& rules, std::string_view valve) {
  return std::find(rules.valves.begin(), rules.valves.end(), valve) != rules.valves.end();
}

std::string deg(double rad) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f deg", rad * 180.0 / M_PI);
  return buf;
}

}  // namespace

std::optional<std::string> validate_command(const Command& c, const CommandRules& rules,
                                            const StatusSnapshot* latest) {
  if (c.kind == CommandKind::kStop) return std::nullopt;
  if (latest == nullptr) return "the control core has not reported yet";
  const std::string state = normalized(latest->state.view());
  const std::string in_state = " in state " + std::string(latest->state.view());
  switch (c.kind) {
    case CommandKind::kTarget: {
      if (c.target_count == 0) return "target: no valve given";
      if (c.target_count > kMaxValveTargets) return "target: more than 16 valves";
      for (std::size_t i = 0; i < c.target_count; ++i) {
        const ValveTarget& t = c.targets[i];
        if (!known(rules, t.valve.view())) return "unknown valve " + std::string(t.valve.view());
        if (!std::isfinite(t.angle_rad) || t.angle_rad < rules.min_angle_rad ||
            t.angle_rad > rules.max_angle_rad) {
          return "angle " + deg(t.angle_rad) + " for " + std::string(t.valve.view()) + " out of range [" +
                 deg(rules.min_angle_rad) + ", " + deg(rules.max_angle_rad) + "]";
        }
      }
      if (state == "fault") return "cannot take target" + in_state + " (stop and clear the fault first)";
      return std::nullopt;
    }
    case CommandKind::kPause:
      if (state == "paused" || state == "idle" || state == "aborting" || state == "fault") {
        return "cannot pause" + in_state;
      }
      return std::nullopt;
    case CommandKind::kResume:
      if (state != "paused") return "cannot resume" + in_state + " (not paused)";
      for (std::size_t f = 0; f < latest->fault_count && f < latest->faults.size(); ++f) {
        // The robot backend's condition (daemon/backends/backend_robot.hpp): a person first.
        const std::string_view name = latest->faults[f].view();
        if (name == "robot_disabled" || name == "robot_estop" || name == "robot_error") {
          return "cannot resume: " + std::string(name) + " (release the e-stop and enable the robot first)";
        }
      }
      return std::nullopt;
    case CommandKind::kAbort:
      if (state == "idle" || state == "aborting" || state == "fault") return "cannot abort" + in_state;
      return std::nullopt;
    case CommandKind::kLight:
    case CommandKind::kDarken:
      if (!latest->simulator) return std::string(to_string(c.kind)) + ": only with the simulator backend";
      if (!known(rules, c.valve.view())) return "unknown valve " + std::string(c.valve.view());
      return std::nullopt;
    case CommandKind::kStop:
      break;
  }
  return std::nullopt;
}

}  // namespace valved
