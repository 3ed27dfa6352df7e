#pragma once
/// Something that happened, pushed by the control core as it happens (a transition with its
/// reason, a valve finished with its outcome, a rejected command, a fault). DDS-independent.

#include <cstdint>
#include <string_view>

#include "daemon/dds/fixed_string.hpp"

namespace valved {

enum class EventKind : std::uint8_t { kTransition, kValveFinished, kCommandRejected, kFault };
enum class Outcome : std::uint8_t { kNone, kSuccess, kFailure, kAborted };

struct Event {
  EventKind kind = EventKind::kTransition;
  std::int64_t stamp_ns = 0;  ///< CLOCK_REALTIME; 0: stamped by the DDS thread
  NameString from_state;
  NameString to_state;
  ReasonString reason;
  ValveString valve;                 ///< kValveFinished, kCommandRejected: the valve concerned
  Outcome outcome = Outcome::kNone;  ///< kValveFinished
  std::uint64_t command_id = 0;      ///< kCommandRejected
  double e_p_m = 0.0;                ///< errors of eq. (11) at the time [m], [rad]
  double e_o_rad = 0.0;
};

std::string_view to_string(EventKind kind) noexcept;
std::string_view to_string(Outcome outcome) noexcept;

}  // namespace valved
