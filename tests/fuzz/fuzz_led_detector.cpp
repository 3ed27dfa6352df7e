// The LED detector (vision/, sec. 3.1) on arbitrary images: width and height 1..2000, any of
// OpenCV's pixel types, pixels from the input (repeated to fill the frame), either mode, with a
// camera of the frame's size (or not). It must answer kBadImage for what it does not take (a
// type other than CV_8UC3, a size other than the camera's) and otherwise give a reason, and four
// finite points when found; never crash. A second frame exercises the tracking window.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include <opencv2/core.hpp>

#include "fuzz_input.hpp"
#include "vision/led_detector.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::FuzzInput in(data, size);
  const int width = 1 + static_cast<int>(in.take<std::uint16_t>() % 2000);
  const int height = 1 + static_cast<int>(in.take<std::uint16_t>() % 2000);
  static const int kTypes[] = {CV_8UC3,  CV_8UC1,  CV_8UC4,  CV_8SC3,  CV_16UC1, CV_16UC3,
                               CV_16SC3, CV_32SC3, CV_32FC1, CV_32FC3, CV_64FC3, CV_8UC2};
  const int type = kTypes[in.byte() % (sizeof kTypes / sizeof kTypes[0])];
  const std::uint8_t flags = in.byte();

  vision::CameraModel camera;
  camera.width = (flags & 0x01) ? width + 1 : width;
  camera.height = height;
  camera.fx = camera.fy = 0.3 * std::max(width, height) + 1.0;
  camera.cx = 0.5 * width;
  camera.cy = 0.5 * height;
  if (flags & 0x02) camera.distortion = {-0.2, 0.05, 0.001, -0.001, 0.0};
  vision::LedDetectorParams params;
  params.mode = (flags & 0x04) ? vision::DetectorMode::kPaper : vision::DetectorMode::kFast;
  params.tracking = (flags & 0x08) == 0;
  params.recover_fourth = (flags & 0x10) == 0;
  vision::LedDetector detector(camera, params);

  cv::Mat frame(height, width, type);
  const std::size_t want = frame.total() * frame.elemSize();
  const std::size_t have = in.left();
  auto* dst = frame.ptr<std::uint8_t>();
  if (have == 0) {
    std::memset(dst, 0, want);
  } else {
    for (std::size_t off = 0; off < want; off += have)
      std::memcpy(dst + off, in.here(), std::min(have, want - off));
  }

  const bool takes = type == CV_8UC3 && camera.width == width && camera.height == height;
  for (int pass = 0; pass < ((flags & 0x20) ? 2 : 1); ++pass) {
    const vision::LedDetection d = detector.detect(frame);
    if (!takes) {
      FUZZ_CHECK(!d.found && d.reason == vision::DetectReason::kBadImage);
      continue;
    }
    FUZZ_CHECK(d.found == (d.reason == vision::DetectReason::kFound));
    FUZZ_CHECK(d.reason != vision::DetectReason::kBadImage);
    if (d.found) {
      for (const auto& p : d.points) FUZZ_CHECK(p.allFinite());
    }
    if (pass == 0 && (flags & 0x40)) cv::flip(frame, frame, 1);  // the valve moved
  }
  return 0;
}
