#pragma once
/// valved::CameraBackend: one camera as a vision thread sees it: wait for the next frame and
/// get it with its capture time on the DaemonClock. Blocking and allocating are allowed here;
/// nothing but rejected() is called from the control thread.

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace valved {

class CameraBackend {
 public:
  virtual ~CameraBackend() = default;

  /// Waits for the next frame and puts it into out_bgr (CV_8UC3) with its exposure time
  /// capture_t [s]. False when there is no frame this time (timeout, device error, end of a
  /// file, closed); out_bgr may then be empty. Device errors are values, not exceptions.
  virtual bool grab(cv::Mat& out_bgr, double& capture_t) = 0;
  /// Makes a waiting and every later grab() return false promptly. Any thread.
  virtual void close() noexcept = 0;
  /// "sim head", "opencv /dev/video0", ... for logs.
  virtual std::string describe() const = 0;
  /// Whether the daemon wants this camera's frames now (it grabs only those). A camera that
  /// streams on request (over DDS: Baxter streams two at most) asks for them; others ignore it.
  virtual void set_wanted(bool /*wanted*/) noexcept {}
  /// Its counters for logs ("412 frames, rejected: wrong_size 3"); empty if it keeps none. Any thread.
  virtual std::string counters() const { return {}; }
  /// Frames it refused so far (over DDS: wrong size, encoding, step, data or stamp). RT-safe:
  /// the control thread puts it in status.
  virtual std::uint64_t rejected() const noexcept { return 0; }
};

}  // namespace valved
