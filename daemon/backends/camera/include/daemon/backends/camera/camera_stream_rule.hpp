#pragma once
/// Baxter's bandwidth limit as a rule: at most two of its three cameras stream at once. A camera
/// that streams keeps streaming while it is requested; a newly requested one starts only while
/// fewer than the limit stream (in fsm::CameraId order when several ask at once), so a third is
/// refused, as Baxter refuses to open it, until another one is no longer requested. Pure.

#include <cstdint>

#include "fsm/camera_observation.hpp"

namespace valved {

/// Cameras as a bit mask: bit c is fsm::CameraId c.
using CameraMask = std::uint8_t;
inline constexpr CameraMask camera_bit(fsm::CameraId id) noexcept {
  return static_cast<CameraMask>(1u << static_cast<unsigned>(id));
}
/// Baxter streams this many cameras at once at most.
inline constexpr int kBaxterMaxStreams = 2;

class CameraStreamRule {
 public:
  explicit CameraStreamRule(int max_streams = kBaxterMaxStreams) noexcept : max_(max_streams) {}

  /// The cameras streaming once `requested` is the request. RT-safe.
  CameraMask update(CameraMask requested) noexcept {
    streaming_ = static_cast<CameraMask>(streaming_ & requested);
    for (int c = 0; c < fsm::kCameras; ++c) {
      const auto bit = static_cast<CameraMask>(1u << c);
      if ((requested & bit) != 0 && (streaming_ & bit) == 0 && count(streaming_) < max_)
        streaming_ = static_cast<CameraMask>(streaming_ | bit);
    }
    refused_ = static_cast<CameraMask>(requested & ~streaming_);
    return streaming_;
  }
  CameraMask streaming() const noexcept { return streaming_; }
  /// Requested at the last update but not streaming (over the limit).
  CameraMask refused() const noexcept { return refused_; }

  static int count(CameraMask m) noexcept {
    int n = 0;
    for (; m != 0; m = static_cast<CameraMask>(m & (m - 1))) ++n;
    return n;
  }

 private:
  int max_;
  CameraMask streaming_ = 0;
  CameraMask refused_ = 0;
};

}  // namespace valved
