#pragma once
/// Which operator commands the daemon takes: an unknown valve, an angle out of range, a
/// simulator-only command on a real robot, or a command the current state cannot take is
/// rejected with a reason (sent back in the acknowledgement and as an event) and changes
/// nothing. Runs on the DDS thread against the newest status snapshot, so the acknowledgement
/// does not wait for a control tick.

#include <optional>
#include <string>
#include <vector>

#include "daemon/dds/operator_command.hpp"
#include "daemon/dds/status_snapshot.hpp"

namespace valved {

struct CommandRules {
  std::vector<std::string> valves;              ///< every "PANEL/VALVE" the daemon knows; empty: none
  double min_angle_rad = 0.017453292519943295;  ///< 1 deg: smaller turns are a typo
  double max_angle_rad = 6.283185307179586;     ///< one full turn per command
};

/// The reason a command must be rejected, or nothing when it may go to the control core.
/// latest: the newest snapshot (nullptr before the control core published one). State names
/// are compared ignoring case and '_', so "HeadSearch" and "head_search" are the same state.
///   target:        known valves, angles in range, at most kMaxValveTargets; not in Fault
///   pause:         not when already Paused, nor in Idle, Aborting, Fault
///   resume:        only in Paused
///   abort:         only while working on a valve (not Idle, Aborting, Fault)
///   stop:          always (it is the safe command)
///   light, darken: known valve, simulator backend only
std::optional<std::string> validate_command(const Command& command, const CommandRules& rules,
                                            const StatusSnapshot* latest);

}  // namespace valved
