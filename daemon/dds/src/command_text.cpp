#include "daemon/dds/command_text.hpp"

#include <cmath>
#include <cstdlib>

namespace valved {

bool parse_finite_number(const std::string& s, double& out) noexcept {
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && std::isfinite(out);
}

bool parse_valve_target(const std::string& spec, const ProcedureConfig& p, ValveTarget& t, std::string& why) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t colon = spec.find(':', start);
    parts.push_back(spec.substr(start, colon == std::string::npos ? std::string::npos : colon - start));
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  const std::string& valve = parts[0];
  const std::size_t slash = valve.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == valve.size() ||
      valve.find('/', slash + 1) != std::string::npos) {
    why = "'" + spec + "': expected PANEL/VALVE";
    return false;
  }
  if (valve.size() > ValveString::kCapacity) {
    why = "'" + spec + "': valve name too long";
    return false;
  }
  t.valve.assign(valve);
  t.direction = p.default_direction == "ccw" ? kinematics::Direction::kCounterClockwise
                                             : kinematics::Direction::kClockwise;
  double deg = p.default_turn_deg;
  bool have_dir = false, have_deg = false;
  for (std::size_t i = 1; i < parts.size(); ++i) {
    if (!have_dir && !have_deg && (parts[i] == "cw" || parts[i] == "ccw")) {
      t.direction =
          parts[i] == "cw" ? kinematics::Direction::kClockwise : kinematics::Direction::kCounterClockwise;
      have_dir = true;
    } else if (!have_deg && parse_finite_number(parts[i], deg)) {
      have_deg = true;
    } else {
      why = "'" + spec + "': expected PANEL/VALVE[:cw|:ccw][:DEG]";
      return false;
    }
  }
  t.angle_rad = deg * M_PI / 180.0;
  // 1e308 deg is a finite number whose radians are not.
  if (!std::isfinite(t.angle_rad)) {
    why = "'" + spec + "': angle out of range";
    return false;
  }
  return true;
}

bool parse_operator_command(const std::vector<std::string>& words, const ProcedureConfig& procedure,
                            Command& c, std::string& why) {
  if (words.empty()) {
    why = "no command";
    return false;
  }
  const std::string& cmd = words[0];
  const std::vector<std::string> rest(words.begin() + 1, words.end());
  if (cmd == "target") {
    if (rest.empty()) {
      why = "target needs at least one PANEL/VALVE";
      return false;
    }
    if (rest.size() > kMaxValveTargets) {
      why = "at most 16 valves per target command";
      return false;
    }
    c.kind = CommandKind::kTarget;
    c.target_count = 0;
    for (const std::string& spec : rest) {
      if (!parse_valve_target(spec, procedure, c.targets[c.target_count], why)) return false;
      ++c.target_count;
    }
    return true;
  }
  if (cmd == "pause" || cmd == "resume" || cmd == "abort" || cmd == "stop") {
    if (!rest.empty()) {
      why = cmd + " takes no arguments";
      return false;
    }
    c.kind = cmd == "pause"    ? CommandKind::kPause
             : cmd == "resume" ? CommandKind::kResume
             : cmd == "abort"  ? CommandKind::kAbort
                               : CommandKind::kStop;
    return true;
  }
  if (cmd == "light" || cmd == "darken") {
    if (rest.size() != 1 || rest[0].find('/') == std::string::npos) {
      why = cmd + " needs one PANEL/VALVE";
      return false;
    }
    if (rest[0].size() > ValveString::kCapacity) {
      why = "valve name too long";
      return false;
    }
    c.kind = cmd == "light" ? CommandKind::kLight : CommandKind::kDarken;
    c.valve.assign(rest[0]);
    return true;
  }
  why = "unknown command '" + cmd + "'";
  return false;
}

}  // namespace valved
