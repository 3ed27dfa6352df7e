#pragma once
/// The cache-line size the lock-free types pad to, so the two sides never share a line.

#include <cstddef>

namespace rt {

/// Bytes per cache line on the targets valved runs on (x86-64, aarch64). A constant rather than
/// std::hardware_destructive_interference_size, whose value GCC warns may change between builds.
inline constexpr std::size_t kCacheLine = 64;

}  // namespace rt
