#pragma once
/// An operator's command as the control core receives it: DDS-independent, fixed size,
/// copied through a wait-free queue from the DDS thread to the control thread.

#include <array>
#include <cstdint>
#include <string_view>

#include "daemon/dds/fixed_string.hpp"
#include "kinematics/direction.hpp"

namespace valved {

/// Sense of the last joint's rotation that turns a valve (seen from the robot).

/// One valve to turn: its "PANEL/VALVE" name, direction and angle [rad].
struct ValveTarget {
  ValveString valve;
  kinematics::Direction direction = kinematics::Direction::kClockwise;
  double angle_rad = 0.0;
};

enum class CommandKind : std::uint8_t { kTarget, kPause, kResume, kAbort, kStop, kLight, kDarken };

constexpr std::size_t kMaxValveTargets = 16;  ///< per command and in the pending queue (idl kMaxValves)

struct Command {
  std::uint64_t id = 0;  ///< chosen by the sender, echoed in the acknowledgement
  CommandKind kind = CommandKind::kStop;
  std::uint8_t target_count = 0;                        ///< kTarget: entries used in targets
  std::array<ValveTarget, kMaxValveTargets> targets{};  ///< kTarget: highest priority first
  ValveString valve;                                    ///< kLight / kDarken (simulator only)
};

/// "target", "pause", ... RT-safe.
std::string_view to_string(CommandKind kind) noexcept;
/// "cw" or "ccw". RT-safe.

}  // namespace valved
