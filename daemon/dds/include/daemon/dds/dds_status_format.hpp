#pragma once
/// How valvectl shows status and events: a JSON object per status snapshot (`status --json`),
/// a few readable lines (`status`), and one line per event (`watch`) with the errors and timing
/// of the newest status.

#include <string>

#include "daemon/dds/dds_client.hpp"

namespace valved {

/// The whole status as one JSON object (angles in rad, distances in m, times in s or us).
std::string status_to_json(const RobotStatus& status);
/// A short human-readable summary (state, target, queue, errors, timing, faults).
std::string status_to_text(const RobotStatus& status);
/// One line for an event; latest (may be nullptr) adds e_p, e_o and timing.
std::string event_to_line(const RobotEvent& event, const RobotStatus* latest);
/// A command in valvectl's syntax ("target P1/V2:ccw:90 P1/V3:cw:45", "pause", ...).
std::string command_to_text(const Command& command);

}  // namespace valved
