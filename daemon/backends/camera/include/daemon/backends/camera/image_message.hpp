#pragma once
/// sensor_msgs Image_ (ROS 2's sensor_msgs/Image, Baxter's /cameras/*/image) to and from the
/// CV_8UC3 BGR frames vision takes. Pure: no DDS entity, no clock read. A frame the daemon can
/// not use is a value (ImageReject), never an exception; the checks run before any copy.

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "daemon/backends/camera/image_reject.hpp"
#include "ros2.h"

namespace valved {

using ImageMsg = sensor_msgs_msg_dds__Image_;

/// Whether `msg` is a frame of the camera whose intrinsics are width x height [px]: its size,
/// encoding (bgr8, rgb8, mono8), step (>= width x channels) and data size (= step x height).
ImageReject check_image(const ImageMsg& msg, int width, int height) noexcept;

/// check_image(), then the pixels as BGR into out_bgr (CV_8UC3, reallocated only when its size
/// changes); on a rejection out_bgr is left as it was. Throws nothing but out-of-memory.
ImageReject image_to_bgr(const ImageMsg& msg, int width, int height, cv::Mat& out_bgr);

/// Why check_image() refused it, with the numbers ("wrong_size: 640x400, expected 1280x800").
std::string describe_reject(const ImageMsg& msg, ImageReject reason, int width, int height);

/// A header stamp (CLOCK_REALTIME sec + nanosec) as a CLOCK_MONOTONIC instant [ns], given both
/// clocks read together now. kBadStamp for a zero or malformed stamp, or one more than
/// max_ahead_ns in the future (the sender's clock is ahead of ours); less ahead counts as now.
ImageReject stamp_to_monotonic(std::int32_t sec, std::uint32_t nanosec, std::int64_t realtime_now_ns,
                               std::int64_t monotonic_now_ns, std::int64_t& out_monotonic_ns,
                               std::int64_t max_ahead_ns = 200'000'000) noexcept;

/// The header stamp of a CLOCK_MONOTONIC instant, given both clocks read together now.
builtin_interfaces_msg_dds__Time_ monotonic_to_stamp(std::int64_t monotonic_ns, std::int64_t realtime_now_ns,
                                                     std::int64_t monotonic_now_ns) noexcept;

/// A bgr8 Image_ ready to write, viewing a frame's pixels (no copy): keep the frame alive and
/// unchanged until the write returns. Not thread-safe.
class BgrImageMessage {
 public:
  explicit BgrImageMessage(std::string frame_id);
  /// Points the sample at `bgr` (CV_8UC3; a non-continuous one is copied) with that stamp.
  /// False, and nothing to write, for another type or an empty frame.
  bool set(const cv::Mat& bgr, builtin_interfaces_msg_dds__Time_ stamp);
  const ImageMsg& sample() const noexcept { return msg_; }

 private:
  std::string frame_id_;
  std::string encoding_ = "bgr8";
  cv::Mat continuous_;
  ImageMsg msg_{};
};

}  // namespace valved
