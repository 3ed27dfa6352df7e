#pragma once
/// valved::DdsCamera: a camera read over DDS, as a ROS 2 system sees Baxter's: sensor_msgs
/// Image_ (bgr8, rgb8 or mono8) on the camera's topic (`cameras.<camera>.topic`, by default
/// Baxter's rt/cameras/{head,left_hand,right_hand}_camera/image), with `device: dds`.
///   - Capture time: each frame's header stamp (CLOCK_REALTIME of the sender; the robot's and
///     the daemon's hosts must share time, NTP or PTP) on the DaemonClock. The control core
///     places the measurement at that time.
///   - A frame of another size than the camera's intrinsics (width x height), another encoding,
///     a short step, a data size other than step x height, or a zero or future stamp is dropped
///     and counted by reason (rejects(), counters()); the first of each reason, and then at most
///     one line every 10 s, goes to stderr with the numbers.
///   - Baxter streams two cameras at most: set_wanted() (the daemon calls it as the camera's
///     need changes) asks for the camera through the shared CameraRequestWriter, and drops the
///     frames that were waiting, so the first grab after it is a fresh frame.
/// grab() waits on a waitset with a timeout; close() wakes it through a guard condition.
/// DdsCameras builds the three from the config over one participant and one request writer.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "daemon/backends/backend_camera.hpp"
#include "daemon/backends/camera/camera_request.hpp"
#include "daemon/backends/camera/image_reject.hpp"
#include "daemon/backends/daemon_clock.hpp"
#include "daemon/config/config.hpp"
#include "daemon/dds/dds_entity.hpp"
#include "daemon/dds/dds_participant.hpp"
#include "fsm/camera_observation.hpp"

namespace valved {

class DdsCamera final : public CameraBackend {
 public:
  /// Reads camera.topic; `requests` (may be null: no requests) is told what set_wanted() says.
  /// grab() returns false after grab_timeout_s without a usable frame. Throws DdsError.
  DdsCamera(std::shared_ptr<DdsParticipant> participant, std::shared_ptr<CameraRequestWriter> requests,
            fsm::CameraId id, const CameraConfig& camera, const DaemonClock& clock,
            double grab_timeout_s = 0.5);
  ~DdsCamera() override;

  bool grab(cv::Mat& out_bgr, double& capture_t) override;
  void close() noexcept override;
  std::string describe() const override { return "dds " + topic_; }
  void set_wanted(bool wanted) noexcept override;
  /// "412 frames, 3 superseded, rejected: wrong_size 3". Any thread.
  std::string counters() const override;
  std::uint64_t rejected() const noexcept override { return rejects_.total(); }

  /// Frames handed out by grab(). Any thread.
  std::uint64_t frames() const noexcept { return frames_.load(std::memory_order_relaxed); }
  /// Good frames not handed out: a newer one came in the same take, or they waited while the
  /// camera was not wanted. Any thread.
  std::uint64_t superseded() const noexcept { return superseded_.load(std::memory_order_relaxed); }
  const ImageRejectCounts& rejects() const noexcept { return rejects_; }

 private:
  /// Takes what is there; the newest good frame into out. False when there was none.
  bool take_newest(cv::Mat& out_bgr, double& capture_t);
  void log_reject(const std::string& what);

  std::shared_ptr<DdsParticipant> participant_;
  std::shared_ptr<CameraRequestWriter> requests_;
  fsm::CameraId id_;
  std::string topic_;
  int width_, height_;
  const DaemonClock& clock_;
  dds_duration_t timeout_ns_;
  DdsEntity topic_entity_, reader_, condition_, guard_, waitset_;
  std::atomic<bool> closed_{false};
  std::atomic<std::uint64_t> frames_{0}, superseded_{0};
  ImageRejectCounts rejects_;
  std::chrono::steady_clock::time_point next_log_{};
};

/// The daemon's cameras over DDS: one participant (config.dds) and one CameraRequestWriter
/// (config.cameras.request_topic) shared by every DdsCamera it makes.
class DdsCameras {
 public:
  /// Throws DdsError. The clock must outlive the cameras.
  DdsCameras(const Config& config, const DaemonClock& clock);
  /// Camera `id` as configured (its topic and size). It may outlive this object.
  std::unique_ptr<CameraBackend> camera(fsm::CameraId id) const;
  const CameraRequestWriter& requests() const noexcept { return *requests_; }

 private:
  CamerasConfig cameras_;
  const DaemonClock& clock_;
  std::shared_ptr<DdsParticipant> participant_;
  std::shared_ptr<CameraRequestWriter> requests_;
};

}  // namespace valved
