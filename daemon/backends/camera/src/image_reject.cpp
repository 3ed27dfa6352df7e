#include "daemon/backends/camera/image_reject.hpp"

namespace valved {

const char* to_string(ImageReject reason) noexcept {
  switch (reason) {
    case ImageReject::kNone:
      return "ok";
    case ImageReject::kWrongSize:
      return "wrong_size";
    case ImageReject::kBadEncoding:
      return "bad_encoding";
    case ImageReject::kBadStep:
      return "bad_step";
    case ImageReject::kShortData:
      return "short_data";
    case ImageReject::kLongData:
      return "long_data";
    case ImageReject::kBadStamp:
      return "bad_stamp";
  }
  return "unknown";
}

std::uint64_t ImageRejectCounts::total() const noexcept {
  std::uint64_t n = 0;
  for (int r = 1; r < kImageRejectCount; ++r) n += count(static_cast<ImageReject>(r));
  return n;
}

std::string ImageRejectCounts::describe() const {
  std::string s;
  for (int r = 1; r < kImageRejectCount; ++r) {
    const auto reason = static_cast<ImageReject>(r);
    const std::uint64_t n = count(reason);
    if (n == 0) continue;
    if (!s.empty()) s += ", ";
    s += std::string(to_string(reason)) + " " + std::to_string(n);
  }
  return s.empty() ? "none" : s;
}

}  // namespace valved
