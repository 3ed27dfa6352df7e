// Names of the enumerations of status_snapshot.hpp, operator_command.hpp and status_event.hpp,
// as they appear in status, events and valvectl's output.
#include "daemon/dds/status_snapshot.hpp"

#include "daemon/dds/operator_command.hpp"
#include "daemon/dds/status_event.hpp"

namespace valved {

std::string_view to_string(CommandKind kind) noexcept {
  switch (kind) {
    case CommandKind::kTarget:
      return "target";
    case CommandKind::kPause:
      return "pause";
    case CommandKind::kResume:
      return "resume";
    case CommandKind::kAbort:
      return "abort";
    case CommandKind::kStop:
      return "stop";
    case CommandKind::kLight:
      return "light";
    case CommandKind::kDarken:
      return "darken";
  }
  return "unknown";
}

std::string_view to_string(EventKind kind) noexcept {
  switch (kind) {
    case EventKind::kTransition:
      return "transition";
    case EventKind::kValveFinished:
      return "valve_finished";
    case EventKind::kCommandRejected:
      return "command_rejected";
    case EventKind::kFault:
      return "fault";
  }
  return "unknown";
}

std::string_view to_string(Outcome outcome) noexcept {
  switch (outcome) {
    case Outcome::kNone:
      return "none";
    case Outcome::kSuccess:
      return "success";
    case Outcome::kFailure:
      return "failure";
    case Outcome::kAborted:
      return "aborted";
  }
  return "unknown";
}

std::string_view to_string(ActiveArm arm) noexcept {
  switch (arm) {
    case ActiveArm::kNone:
      return "none";
    case ActiveArm::kLeft:
      return "left";
    case ActiveArm::kRight:
      return "right";
  }
  return "unknown";
}

}  // namespace valved
