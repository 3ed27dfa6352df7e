#pragma once
/// Why a camera frame that arrived over DDS (sensor_msgs Image_) was not used, as a value that
/// prints as a word ("wrong_size", ...), and a counter per reason. A rejected frame is counted
/// and dropped; it never throws or reaches vision.

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

namespace valved {

enum class ImageReject : std::uint8_t {
  kNone = 0,     ///< accepted
  kWrongSize,    ///< width x height is not the configured camera's (its intrinsics' image size)
  kBadEncoding,  ///< not bgr8, rgb8 or mono8
  kBadStep,      ///< row stride below width x bytes per pixel
  kShortData,    ///< fewer bytes than step x height
  kLongData,     ///< more bytes than step x height
  kBadStamp,     ///< no stamp (0), or one too far in the future for this host's clock
};
inline constexpr int kImageRejectCount = 7;

/// "ok", "wrong_size", "bad_encoding", "bad_step", "short_data", "long_data", "bad_stamp".
const char* to_string(ImageReject reason) noexcept;

/// Frames rejected so far, by reason. Written by one camera thread, read by any.
class ImageRejectCounts {
 public:
  void add(ImageReject reason) noexcept {
    counts_[static_cast<std::size_t>(reason)].fetch_add(1, std::memory_order_relaxed);
  }
  std::uint64_t count(ImageReject reason) const noexcept {
    return counts_[static_cast<std::size_t>(reason)].load(std::memory_order_relaxed);
  }
  /// All reasons but kNone.
  std::uint64_t total() const noexcept;
  /// "wrong_size 3, bad_step 1" (only reasons seen; "none" when there are none).
  std::string describe() const;

 private:
  std::array<std::atomic<std::uint64_t>, kImageRejectCount> counts_{};
};

}  // namespace valved
