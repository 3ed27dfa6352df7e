#pragma once
/// An operator's command in valvectl's syntax, decoded into a Command: "target P1/V2:ccw:90
/// P1/V3", "pause", "light P1/V2", ... The operator's side of decoding; what the daemon then
/// takes is validate_command()'s call (dds_command_rules.hpp). Pure: no DDS, no I/O.

#include <string>
#include <vector>

#include "daemon/config/config.hpp"
#include "daemon/dds/operator_command.hpp"

namespace valved {

/// A number that is all of `s` and finite ("90", "4.5e1"; not "", "90x", "nan", "inf").
bool parse_finite_number(const std::string& s, double& out) noexcept;

/// PANEL/VALVE[:cw|:ccw][:DEG]: direction and angle default to procedure's. False, with why,
/// for anything else (an empty panel or valve, a second '/', a name over ValveString's capacity,
/// an unknown part). out.angle_rad is the angle as given: its range is validate_command()'s.
bool parse_valve_target(const std::string& spec, const ProcedureConfig& procedure, ValveTarget& out,
                        std::string& why);

/// words[0] is the command (target, pause, resume, abort, stop, light, darken), the rest its
/// arguments. False, with why, for another command or wrong arguments; out.id is left as it was.
bool parse_operator_command(const std::vector<std::string>& words, const ProcedureConfig& procedure,
                            Command& out, std::string& why);

}  // namespace valved
