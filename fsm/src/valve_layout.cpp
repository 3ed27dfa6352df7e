#include "fsm/valve_layout.hpp"

namespace fsm {

const char* to_string(ValveCheck c) noexcept {
  switch (c) {
    case ValveCheck::kKnown:
      return "known";
    case ValveCheck::kUnknownPanel:
      return "unknown panel";
    case ValveCheck::kUnknownValve:
      return "unknown valve";
  }
  return "unknown";
}

}  // namespace fsm
