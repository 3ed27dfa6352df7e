#include "daemon/dds/dds_status_format.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <sstream>

namespace valved {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

std::string quoted(std::string_view s) {
  std::string o = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        o += "\\\"";
        break;
      case '\\':
        o += "\\\\";
        break;
      case '\n':
        o += "\\n";
        break;
      case '\t':
        o += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", c);
          o += b;
        } else {
          o += c;
        }
    }
  }
  return o + "\"";
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

template <std::size_t N>
std::string array(const std::array<double, N>& a) {
  std::string o = "[";
  for (std::size_t i = 0; i < N; ++i) o += (i ? "," : "") + num(a[i]);
  return o + "]";
}

std::string target_json(const ValveTarget& t) {
  return "{\"valve\":" + quoted(t.valve.view()) + ",\"direction\":" + quoted(to_string(t.direction)) +
         ",\"angle_rad\":" + num(t.angle_rad) + "}";
}

std::string estimate_json(const ValveEstimateSnapshot& e) {
  return "{\"valid\":" + std::string(e.valid ? "true" : "false") + ",\"age_s\":" + num(e.age_s) +
         ",\"position_m\":[" + num(e.p_base.x()) + "," + num(e.p_base.y()) + "," + num(e.p_base.z()) +
         "],\"orientation_xyzw\":[" + num(e.q_base.x()) + "," + num(e.q_base.y()) + "," + num(e.q_base.z()) +
         "," + num(e.q_base.w()) + "],\"alpha_rad\":" + num(e.alpha_rad) +
         ",\"beta_rad\":" + num(e.beta_rad) + ",\"phi_rad\":" + num(e.phi_rad) + "}";
}

std::string arm_json(const ArmJointsSnapshot& a) {
  return "{\"position_rad\":" + array(a.position_rad) + ",\"velocity_rad_s\":" + array(a.velocity_rad_s) +
         ",\"command_rad_s\":" + array(a.command_rad_s) + "}";
}

std::string target_text(const ValveTarget& t) {
  char b[128];
  std::snprintf(b, sizeof b, "%s:%s:%g", t.valve.c_str(), std::string(to_string(t.direction)).c_str(),
                std::round(t.angle_rad * kRadToDeg * 10.0) / 10.0);
  return b;
}

std::string clock_text(std::int64_t ns) {
  const std::time_t t = static_cast<std::time_t>(ns / 1000000000);
  std::tm tm{};
  localtime_r(&t, &tm);
  char b[32];
  std::snprintf(b, sizeof b, "%02d:%02d:%02d.%03d", tm.tm_hour, tm.tm_min, tm.tm_sec,
                static_cast<int>((ns / 1000000) % 1000));
  return b;
}

}  // namespace

std::string status_to_json(const RobotStatus& r) {
  const StatusSnapshot& s = r.snapshot;
  std::ostringstream o;
  o << "{\"robot_id\":" << quoted(r.robot_id) << ",\"alive\":" << (r.alive ? "true" : "false")
    << ",\"serial\":" << r.serial << ",\"stamp_ns\":" << s.stamp_ns
    << ",\"simulator\":" << (s.simulator ? "true" : "false") << ",\"state\":" << quoted(s.state.view())
    << ",\"state_phase\":" << quoted(s.state_phase.view())
    << ",\"previous_state\":" << quoted(s.previous_state.view()) << ",\"reason\":" << quoted(s.reason.view())
    << ",\"state_elapsed_s\":" << num(s.state_elapsed_s)
    << ",\"target\":" << (s.has_target ? target_json(s.target) : "null") << ",\"pending\":[";
  for (std::size_t i = 0; i < s.pending_count && i < kMaxValveTargets; ++i) {
    o << (i ? "," : "") << target_json(s.pending[i]);
  }
  o << "],\"active_arm\":" << quoted(to_string(s.active_arm)) << ",\"head_pan_rad\":" << num(s.head_pan_rad)
    << ",\"left\":" << arm_json(s.left) << ",\"right\":" << arm_json(s.right)
    << ",\"latest\":" << estimate_json(s.latest) << ",\"filtered\":" << estimate_json(s.filtered)
    << ",\"e_p_m\":" << num(s.e_p_m) << ",\"e_o_rad\":" << num(s.e_o_rad)
    << ",\"timing\":{\"cycles\":" << s.timing.cycles << ",\"overruns\":" << s.timing.overruns
    << ",\"missed_periods\":" << s.timing.missed_periods << ",\"wake_p50_us\":" << num(s.timing.wake_p50_us)
    << ",\"wake_p99_us\":" << num(s.timing.wake_p99_us) << ",\"wake_max_us\":" << num(s.timing.wake_max_us)
    << ",\"compute_p50_us\":" << num(s.timing.compute_p50_us)
    << ",\"compute_p99_us\":" << num(s.timing.compute_p99_us)
    << ",\"compute_max_us\":" << num(s.timing.compute_max_us) << "},\"vision_latency\":{";
  static constexpr const char* kCameraNames[] = {"head", "left_hand", "right_hand"};
  for (std::size_t c = 0; c < s.vision.size(); ++c) {
    o << (c ? "," : "") << quoted(kCameraNames[c]) << ":{\"results\":" << s.vision[c].results
      << ",\"p50_ms\":" << num(s.vision[c].p50_ms) << ",\"p99_ms\":" << num(s.vision[c].p99_ms)
      << ",\"rejected\":" << s.vision[c].rejected << "}";
  }
  o << "},\"rt\":{\"ok\":" << (s.rt.ok ? "true" : "false")
    << ",\"enforced\":" << (s.rt.enforced ? "true" : "false")
    << ",\"memory_locked\":" << (s.rt.memory_locked ? "true" : "false") << ",\"priority\":" << s.rt.priority
    << ",\"cpu\":" << s.rt.cpu << ",\"message\":" << quoted(s.rt.message.view()) << "},\"faults\":[";
  for (std::size_t i = 0; i < s.fault_count && i < kMaxFaults; ++i)
    o << (i ? "," : "") << quoted(s.faults[i].view());
  o << "],\"commands_accepted\":" << r.commands_accepted << ",\"commands_rejected\":" << r.commands_rejected
    << "}";
  return o.str();
}

std::string status_to_text(const RobotStatus& r) {
  const StatusSnapshot& s = r.snapshot;
  std::ostringstream o;
  o << r.robot_id << ": " << (s.state_phase.empty() ? s.state.view() : s.state_phase.view()) << " for "
    << num(std::round(s.state_elapsed_s * 10) / 10) << " s (" << s.reason.view() << ")"
    << (s.simulator ? " [simulator]" : "") << "\n";
  o << "  target: " << (s.has_target ? target_text(s.target) : std::string("none"));
  if (s.pending_count > 0) {
    o << "  queue:";
    for (std::size_t i = 0; i < s.pending_count && i < kMaxValveTargets; ++i)
      o << " " << target_text(s.pending[i]);
  }
  o << "  arm: " << to_string(s.active_arm) << "  head: " << num(s.head_pan_rad) << " rad\n";
  char b[256];
  std::snprintf(b, sizeof b, "  e_p %.1f mm  e_o %.2f deg  filtered: %s\n", s.e_p_m * 1e3,
                s.e_o_rad * kRadToDeg, s.filtered.valid ? "valid" : "none");
  o << b;
  if (s.filtered.valid) {
    std::snprintf(b, sizeof b, "  valve at [%.3f %.3f %.3f] m  alpha %.2f beta %.2f phi %.2f deg\n",
                  s.filtered.p_base.x(), s.filtered.p_base.y(), s.filtered.p_base.z(),
                  s.filtered.alpha_rad * kRadToDeg, s.filtered.beta_rad * kRadToDeg,
                  s.filtered.phi_rad * kRadToDeg);
    o << b;
  }
  std::snprintf(
      b, sizeof b,
      "  timing: %llu cycles, wake p99 %.0f us max %.0f us, compute p99 %.0f us, %llu overruns, %llu "
      "missed\n",
      static_cast<unsigned long long>(s.timing.cycles), s.timing.wake_p99_us, s.timing.wake_max_us,
      s.timing.compute_p99_us, static_cast<unsigned long long>(s.timing.overruns),
      static_cast<unsigned long long>(s.timing.missed_periods));
  o << b;
  std::snprintf(
      b, sizeof b,
      "  vision capture to use: head p50 %.0f p99 %.0f ms, left %.0f / %.0f ms, right %.0f / %.0f ms\n",
      s.vision[0].p50_ms, s.vision[0].p99_ms, s.vision[1].p50_ms, s.vision[1].p99_ms, s.vision[2].p50_ms,
      s.vision[2].p99_ms);
  o << b;
  if (s.vision[0].rejected + s.vision[1].rejected + s.vision[2].rejected > 0) {
    std::snprintf(b, sizeof b,
                  "  camera frames rejected: head %llu, left %llu, right %llu (the daemon's log says why)\n",
                  static_cast<unsigned long long>(s.vision[0].rejected),
                  static_cast<unsigned long long>(s.vision[1].rejected),
                  static_cast<unsigned long long>(s.vision[2].rejected));
    o << b;
  }
  o << "  rt: " << (s.rt.ok ? "ok" : "degraded") << " (" << s.rt.message.view() << ")\n";
  o << "  faults:";
  if (s.fault_count == 0) o << " none";
  for (std::size_t i = 0; i < s.fault_count && i < kMaxFaults; ++i) o << " " << s.faults[i].view();
  o << "\n";
  return o.str();
}

std::string event_to_line(const RobotEvent& ev, const RobotStatus* latest) {
  const Event& e = ev.event;
  std::ostringstream o;
  o << clock_text(e.stamp_ns) << " " << ev.robot_id << " ";
  switch (e.kind) {
    case EventKind::kTransition:
      o << e.from_state.view() << " -> " << e.to_state.view() << ": " << e.reason.view();
      break;
    case EventKind::kValveFinished:
      o << "valve " << e.valve.view() << " " << to_string(e.outcome) << ": " << e.reason.view();
      break;
    case EventKind::kCommandRejected:
      o << "command rejected: " << e.reason.view();
      break;
    case EventKind::kFault:
      o << "FAULT in " << e.to_state.view() << ": " << e.reason.view();
      break;
  }
  char b[160];
  std::snprintf(b, sizeof b, "  [e_p %.1f mm, e_o %.2f deg", e.e_p_m * 1e3, e.e_o_rad * kRadToDeg);
  o << b;
  if (latest != nullptr) {
    std::snprintf(b, sizeof b, ", wake p99 %.0f us, compute p99 %.0f us, missed %llu",
                  latest->snapshot.timing.wake_p99_us, latest->snapshot.timing.compute_p99_us,
                  static_cast<unsigned long long>(latest->snapshot.timing.missed_periods));
    o << b;
  }
  o << "]";
  return o.str();
}

std::string command_to_text(const Command& c) {
  std::string o(to_string(c.kind));
  if (c.kind == CommandKind::kTarget) {
    for (std::size_t i = 0; i < c.target_count && i < kMaxValveTargets; ++i)
      o += " " + target_text(c.targets[i]);
  } else if (c.kind == CommandKind::kLight || c.kind == CommandKind::kDarken) {
    o += " " + std::string(c.valve.view());
  }
  return o;
}

}  // namespace valved
