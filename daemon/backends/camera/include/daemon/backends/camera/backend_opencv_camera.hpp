#pragma once
/// valved::OpenCvCamera: a real camera (or a video file) through cv::VideoCapture on the
/// configured device: a number opens that V4L2 index, anything else is a path or URL. Frames
/// are stamped on the DaemonClock when read (the driver's own time stamps are not comparable).

#include <atomic>
#include <mutex>
#include <string>

#include <opencv2/videoio.hpp>

#include "daemon/backends/backend_camera.hpp"
#include "daemon/backends/daemon_clock.hpp"
#include "daemon/config/config.hpp"

namespace valved {

class OpenCvCamera final : public CameraBackend {
 public:
  /// Opens camera.device at the configured size and fps; throws std::runtime_error naming the
  /// device when it cannot be opened. The clock must outlive the camera.
  OpenCvCamera(const CameraConfig& camera, const DaemonClock& clock);

  bool grab(cv::Mat& out_bgr, double& capture_t) override;
  void close() noexcept override;
  std::string describe() const override { return "opencv " + device_; }

 private:
  std::string device_;
  const DaemonClock& clock_;
  std::mutex mutex_;  // close() from another thread vs read()
  cv::VideoCapture capture_;
  cv::Mat raw_;
  std::atomic<bool> closed_{false};
};

}  // namespace valved
