#pragma once
/// Named fault flags of the control core. Faults stop the arm (the machine enters kFault); the
/// notices among them only mark a tick. They print as words.

#include <cstddef>
#include <cstdint>

namespace fsm {

struct Faults {
  static constexpr std::uint32_t kRobotSilent = 1u << 0;       ///< no joint reading within the timeout
  static constexpr std::uint32_t kBadRobotReading = 1u << 1;   ///< NaN, out-of-range or refused joints (robot_reading_bad)
  static constexpr std::uint32_t kNonFiniteCommand = 1u << 2;  ///< the law produced NaN/inf (never sent)
  static constexpr std::uint32_t kOverruns = 1u << 3;    ///< repeated deadline overruns (from the driver)
  static constexpr std::uint32_t kVisionDown = 1u << 4;  ///< an active camera silent far beyond its age
  static constexpr int kCount = 5;
};

/// Name of the single flag `bit` ("robot_silent", ...).
const char* fault_name(std::uint32_t bit) noexcept;

/// Writes the names of all set flags, comma-separated, into buf; returns buf. RT-safe.
const char* fault_names(std::uint32_t flags, char* buf, std::size_t size) noexcept;

}  // namespace fsm
