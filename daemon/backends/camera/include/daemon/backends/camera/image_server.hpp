#pragma once
/// valved::ImageServer: the robot's side of a camera over DDS, what Baxter's camera driver and
/// its ROS bridge are to valved. On its own thread it grabs frames from a CameraBackend (in
/// valve-simbot: SimBackend::camera(id), which paces itself at the camera's fps) and publishes
/// each as sensor_msgs Image_ (bgr8, frame_id "head_camera", "left_hand_camera" or
/// "right_hand_camera") on `topic`, stamped with the frame's capture time in CLOCK_REALTIME.
/// Like Baxter it streams a camera only while it is asked for (the camera request on
/// `request_topic`, camera_request.hpp) and never more than two cameras at once: the servers on
/// one participant share one request reader and one CameraStreamRule, so a third requested
/// camera is refused (stats().refused) until one of the two is no longer requested.
///
///   sim.start();                                               // capture times are the world's
///   valved::DdsParticipant participant(config.dds);            // one for the robot process
///   valved::ImageServer head(participant, fsm::CameraId::kHead, config.cameras.head.topic,
///                            sim.camera(fsm::CameraId::kHead), clock, config.cameras.request_topic);
///   head.start();
///   ...
///   head.stop();  // or the destructor; closes the camera and joins the thread
///
/// The participant and the clock (the one the camera's capture times are on) must outlive it.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include <opencv2/core.hpp>

#include "daemon/backends/backend_camera.hpp"
#include "daemon/backends/camera/image_message.hpp"
#include "daemon/backends/daemon_clock.hpp"
#include "daemon/dds/dds_entity.hpp"
#include "daemon/dds/dds_participant.hpp"
#include "fsm/camera_observation.hpp"

namespace valved {

struct ImageServerStats {
  std::uint64_t published = 0;      ///< frames written
  std::uint64_t write_errors = 0;   ///< dds_write failed
  std::uint64_t grab_failures = 0;  ///< the camera gave no frame
  std::uint64_t refused = 0;        ///< times a request for it was refused (two streaming already)
  bool streaming = false;           ///< requested and within the limit now
};

class ImageServer {
 public:
  /// Creates the writer on `topic` (and, first on this participant, the request reader).
  /// Throws DdsError; std::invalid_argument for a null camera.
  ImageServer(DdsParticipant& participant, fsm::CameraId id, std::string topic,
              std::unique_ptr<CameraBackend> camera, const DaemonClock& clock,
              const std::string& request_topic = "rt/valved/camera_request");
  ~ImageServer();
  ImageServer(const ImageServer&) = delete;
  ImageServer& operator=(const ImageServer&) = delete;

  /// Starts the thread (once).
  void start();
  /// Closes the camera and joins the thread. Idempotent; any thread but its own.
  void stop() noexcept;

  /// Any thread.
  ImageServerStats stats() const noexcept;
  fsm::CameraId id() const noexcept { return id_; }
  const std::string& topic() const noexcept { return topic_; }

  class Streams;  // the request and the two-stream rule shared on one participant

 private:
  void run() noexcept;

  fsm::CameraId id_;
  std::string topic_;
  std::unique_ptr<CameraBackend> camera_;
  const DaemonClock& clock_;
  std::shared_ptr<Streams> streams_;
  DdsEntity topic_entity_, writer_;
  cv::Mat frame_;
  BgrImageMessage message_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> published_{0}, write_errors_{0}, grab_failures_{0};
  std::atomic<bool> streaming_{false};
  std::thread thread_;
};

}  // namespace valved
