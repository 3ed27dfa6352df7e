#include "fsm/faults.hpp"

#include <cstring>

namespace fsm {

const char* fault_name(std::uint32_t bit) noexcept {
  switch (bit) {
    case Faults::kRobotSilent:
      return "robot_silent";
    case Faults::kBadRobotReading:
      return "robot_reading_bad";
    case Faults::kNonFiniteCommand:
      return "non_finite_command";
    case Faults::kOverruns:
      return "overruns";
    case Faults::kVisionDown:
      return "vision_down";
    default:
      return "unknown";
  }
}

const char* fault_names(std::uint32_t flags, char* buf, std::size_t size) noexcept {
  if (size == 0) return buf;
  buf[0] = '\0';
  std::size_t used = 0;
  for (int i = 0; i < Faults::kCount; ++i) {
    const std::uint32_t bit = 1u << i;
    if ((flags & bit) == 0) continue;
    const char* name = fault_name(bit);
    const std::size_t n = std::strlen(name) + (used > 0 ? 1 : 0);
    if (used + n + 1 > size) break;
    if (used > 0) buf[used++] = ',';
    std::memcpy(buf + used, name, std::strlen(name) + 1);
    used += std::strlen(name);
  }
  return buf;
}

}  // namespace fsm
