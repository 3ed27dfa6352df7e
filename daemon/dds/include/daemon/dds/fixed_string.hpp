#pragma once
/// A NUL-terminated string of at most N characters stored inline, so plain structs that cross
/// thread boundaries (status snapshots, commands, events) stay allocation-free to copy.

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <string_view>

namespace valved {

template <std::size_t N>
struct FixedString {
  static constexpr std::size_t kCapacity = N;  ///< characters, not counting the NUL
  char chars[N + 1] = {};

  FixedString() = default;
  FixedString(std::string_view s) noexcept { assign(s); }  // NOLINT: implicit by design

  /// Copies s, truncated to N characters. RT-safe.
  void assign(std::string_view s) noexcept {
    const std::size_t n = std::min(s.size(), N);
    std::memcpy(chars, s.data(), n);
    chars[n] = '\0';
  }
  /// The text up to the NUL. RT-safe.
  std::string_view view() const noexcept { return {chars, ::strnlen(chars, N)}; }
  const char* c_str() const noexcept { return chars; }
  bool empty() const noexcept { return chars[0] == '\0'; }
  friend bool operator==(const FixedString& a, std::string_view b) noexcept { return a.view() == b; }
};

using NameString = FixedString<31>;        ///< state, fault or robot names (matches idl Name)
using ValveString = FixedString<63>;       ///< "PANEL/VALVE" (matches idl ValveName)
using StatePhaseString = FixedString<63>;  ///< "state/phase" (matches idl StatePhase)
using ReasonString = FixedString<159>;     ///< why a transition or a rejection (matches idl Reason)

}  // namespace valved
