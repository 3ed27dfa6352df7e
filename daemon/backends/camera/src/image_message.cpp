#include "daemon/backends/camera/image_message.hpp"

#include <cstring>

#include <opencv2/imgproc.hpp>

namespace valved {

namespace {

/// Bytes per pixel of an encoding valved reads; 0 for any other.
int channels_of(const char* encoding) noexcept {
  if (encoding == nullptr) return 0;
  if (std::strcmp(encoding, "bgr8") == 0 || std::strcmp(encoding, "rgb8") == 0) return 3;
  if (std::strcmp(encoding, "mono8") == 0) return 1;
  return 0;
}

}  // namespace

ImageReject check_image(const ImageMsg& msg, int width, int height) noexcept {
  // A frame without pixels is no camera's, whatever size the caller asks for (fuzz_dds_samples:
  // a 0-wide frame of a 0-wide camera passed, and image_to_bgr returned an empty Mat as a frame).
  if (msg.width == 0 || msg.height == 0 || static_cast<std::int64_t>(msg.width) != width ||
      static_cast<std::int64_t>(msg.height) != height)
    return ImageReject::kWrongSize;
  const int channels = channels_of(msg.encoding);
  if (channels == 0) return ImageReject::kBadEncoding;
  if (static_cast<std::uint64_t>(msg.step) < static_cast<std::uint64_t>(msg.width) * channels)
    return ImageReject::kBadStep;
  const std::uint64_t want = static_cast<std::uint64_t>(msg.step) * msg.height;
  const std::uint64_t have = msg.data._buffer == nullptr ? 0 : msg.data._length;
  if (have < want) return ImageReject::kShortData;
  if (have > want) return ImageReject::kLongData;
  return ImageReject::kNone;
}

ImageReject image_to_bgr(const ImageMsg& msg, int width, int height, cv::Mat& out_bgr) {
  const ImageReject r = check_image(msg, width, height);
  if (r != ImageReject::kNone) return r;
  const int channels = channels_of(msg.encoding);
  // A header over the sample's bytes with its own stride; OpenCV reads, never writes, through it.
  const cv::Mat in(height, width, channels == 3 ? CV_8UC3 : CV_8UC1, static_cast<void*>(msg.data._buffer),
                   msg.step);
  out_bgr.create(height, width, CV_8UC3);
  if (channels == 1) {
    cv::cvtColor(in, out_bgr, cv::COLOR_GRAY2BGR);
  } else if (std::strcmp(msg.encoding, "rgb8") == 0) {
    cv::cvtColor(in, out_bgr, cv::COLOR_RGB2BGR);
  } else {
    in.copyTo(out_bgr);
  }
  return ImageReject::kNone;
}

std::string describe_reject(const ImageMsg& msg, ImageReject reason, int width, int height) {
  const std::string name = to_string(reason);
  const std::string size = std::to_string(msg.width) + "x" + std::to_string(msg.height);
  switch (reason) {
    case ImageReject::kWrongSize:
      return name + ": " + size + ", expected " + std::to_string(width) + "x" + std::to_string(height);
    case ImageReject::kBadEncoding:
      return name + ": '" + std::string(msg.encoding ? msg.encoding : "") + "', expected bgr8, rgb8 or mono8";
    case ImageReject::kBadStep:
      return name + ": step " + std::to_string(msg.step) + " for " + std::to_string(msg.width) + " px of " +
             std::string(msg.encoding ? msg.encoding : "");
    case ImageReject::kShortData:
    case ImageReject::kLongData:
      return name + ": " + std::to_string(msg.data._length) + " bytes, step x height is " +
             std::to_string(static_cast<std::uint64_t>(msg.step) * msg.height);
    case ImageReject::kBadStamp:
      return name + ": " + std::to_string(msg.header.stamp.sec) + " s " +
             std::to_string(msg.header.stamp.nanosec) +
             " ns (zero, malformed, or ahead of this host's clock)";
    case ImageReject::kNone:
      break;
  }
  return name;
}

ImageReject stamp_to_monotonic(std::int32_t sec, std::uint32_t nanosec, std::int64_t realtime_now_ns,
                               std::int64_t monotonic_now_ns, std::int64_t& out_monotonic_ns,
                               std::int64_t max_ahead_ns) noexcept {
  if (sec < 0 || nanosec >= 1'000'000'000u || (sec == 0 && nanosec == 0)) return ImageReject::kBadStamp;
  const std::int64_t stamp_ns = static_cast<std::int64_t>(sec) * 1'000'000'000 + nanosec;
  const std::int64_t ahead_ns = stamp_ns - realtime_now_ns;
  if (ahead_ns > max_ahead_ns) return ImageReject::kBadStamp;
  // Within the tolerance a frame from the future is from now: its age is never negative.
  out_monotonic_ns = monotonic_now_ns + (ahead_ns > 0 ? 0 : ahead_ns);
  return ImageReject::kNone;
}

builtin_interfaces_msg_dds__Time_ monotonic_to_stamp(std::int64_t monotonic_ns, std::int64_t realtime_now_ns,
                                                     std::int64_t monotonic_now_ns) noexcept {
  const std::int64_t stamp_ns = realtime_now_ns + (monotonic_ns - monotonic_now_ns);
  builtin_interfaces_msg_dds__Time_ t{};
  t.sec = static_cast<std::int32_t>(stamp_ns / 1'000'000'000);
  t.nanosec = static_cast<std::uint32_t>(stamp_ns % 1'000'000'000);
  return t;
}

BgrImageMessage::BgrImageMessage(std::string frame_id) : frame_id_(std::move(frame_id)) {
  msg_.header.frame_id = frame_id_.data();
  msg_.encoding = encoding_.data();
}

bool BgrImageMessage::set(const cv::Mat& bgr, builtin_interfaces_msg_dds__Time_ stamp) {
  if (bgr.empty() || bgr.type() != CV_8UC3) return false;
  const cv::Mat* pixels = &bgr;
  if (!bgr.isContinuous()) {
    bgr.copyTo(continuous_);
    pixels = &continuous_;
  }
  msg_.header.stamp = stamp;
  msg_.height = static_cast<std::uint32_t>(pixels->rows);
  msg_.width = static_cast<std::uint32_t>(pixels->cols);
  msg_.is_bigendian = 0;
  msg_.step = static_cast<std::uint32_t>(pixels->step[0]);
  msg_.data._buffer = pixels->data;
  msg_.data._length = static_cast<std::uint32_t>(pixels->total() * pixels->elemSize());
  msg_.data._maximum = msg_.data._length;
  msg_.data._release = false;
  return true;
}

}  // namespace valved
