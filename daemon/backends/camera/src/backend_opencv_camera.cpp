#include "daemon/backends/camera/backend_opencv_camera.hpp"

#include <cctype>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace valved {

namespace {

bool all_digits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

}  // namespace

OpenCvCamera::OpenCvCamera(const CameraConfig& camera, const DaemonClock& clock)
    : device_(camera.device), clock_(clock) {
  const bool opened = all_digits(device_) ? capture_.open(std::stoi(device_)) : capture_.open(device_);
  if (!opened || !capture_.isOpened()) throw std::runtime_error("camera '" + device_ + "': cannot be opened");
  // Requests, not guarantees: a file ignores them; the pipeline rejects frames of another size.
  capture_.set(cv::CAP_PROP_FRAME_WIDTH, camera.width);
  capture_.set(cv::CAP_PROP_FRAME_HEIGHT, camera.height);
  capture_.set(cv::CAP_PROP_FPS, camera.fps);
}

bool OpenCvCamera::grab(cv::Mat& out_bgr, double& capture_t) {
  std::lock_guard lock(mutex_);
  if (closed_.load(std::memory_order_acquire) || !capture_.isOpened()) return false;
  bool ok = false;
  try {
    ok = capture_.read(raw_);
  } catch (const cv::Exception&) {
    ok = false;  // a driver error is a missing frame
  }
  capture_t = clock_.now();
  if (!ok || raw_.empty()) {
    out_bgr.release();
    return false;
  }
  if (raw_.type() == CV_8UC3) {
    raw_.copyTo(out_bgr);
  } else if (raw_.type() == CV_8UC1) {
    cv::cvtColor(raw_, out_bgr, cv::COLOR_GRAY2BGR);
  } else if (raw_.type() == CV_8UC4) {
    cv::cvtColor(raw_, out_bgr, cv::COLOR_BGRA2BGR);
  } else {
    out_bgr.release();
    return false;
  }
  return true;
}

void OpenCvCamera::close() noexcept {
  closed_.store(true, std::memory_order_release);
  std::lock_guard lock(mutex_);
  capture_.release();
}

}  // namespace valved
