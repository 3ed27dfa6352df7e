#pragma once
/// kinematics::Direction: the sense a valve wheel is turned in, as seen by the robot facing it.
/// The project's one direction type: the operator's command, the scene's schedule, a job and the
/// last joint's turn all carry it.

#include <cstdint>

namespace kinematics {

enum class Direction : std::uint8_t { kClockwise = 0, kCounterClockwise = 1 };

/// "cw" or "ccw", the word the config, the scenes and the operator's tools use.
constexpr const char* to_string(Direction d) noexcept {
  return d == Direction::kClockwise ? "cw" : "ccw";
}

}  // namespace kinematics
