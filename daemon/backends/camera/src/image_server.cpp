#include "daemon/backends/camera/image_server.hpp"

#include <array>
#include <chrono>
#include <map>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "camera_dds.hpp"
#include "daemon/backends/camera/camera_request.hpp"
#include "daemon/backends/camera/camera_stream_rule.hpp"
#include "daemon/dds/dds_error.hpp"

namespace valved {

/// One request reader and one CameraStreamRule for every server on a participant, so the
/// limit holds across the robot's cameras.
class ImageServer::Streams {
 public:
  Streams(const DdsParticipant& participant, const std::string& request_topic)
      : reader_(participant, request_topic) {}

  /// Whether camera `id` streams now (the request read anew).
  bool may_stream(fsm::CameraId id) noexcept {
    std::lock_guard lock(mutex_);
    const CameraMask streaming = rule_.update(reader_.requested());
    const CameraMask bit = camera_bit(id);
    const bool refused = (rule_.refused() & bit) != 0;
    if (refused && !refused_[static_cast<std::size_t>(id)]) ++refusals_[static_cast<std::size_t>(id)];
    refused_[static_cast<std::size_t>(id)] = refused;
    return (streaming & bit) != 0;
  }
  std::uint64_t refusals(fsm::CameraId id) const noexcept {
    std::lock_guard lock(mutex_);
    return refusals_[static_cast<std::size_t>(id)];
  }

  /// The participant's shared instance (made by the first server on it).
  static std::shared_ptr<Streams> of(const DdsParticipant& participant, const std::string& request_topic) {
    static std::mutex registry_mutex;
    static std::map<std::pair<dds_entity_t, std::string>, std::weak_ptr<Streams>> registry;
    std::lock_guard lock(registry_mutex);
    auto& slot = registry[{participant.get(), request_topic}];
    std::shared_ptr<Streams> s = slot.lock();
    if (!s) {
      s = std::make_shared<Streams>(participant, request_topic);
      slot = s;
    }
    return s;
  }

 private:
  mutable std::mutex mutex_;
  CameraRequestReader reader_;
  CameraStreamRule rule_;
  std::array<bool, fsm::kCameras> refused_{};
  std::array<std::uint64_t, fsm::kCameras> refusals_{};
};

ImageServer::ImageServer(DdsParticipant& participant, fsm::CameraId id, std::string topic,
                         std::unique_ptr<CameraBackend> camera, const DaemonClock& clock,
                         const std::string& request_topic)
    : id_(id),
      topic_(std::move(topic)),
      camera_(std::move(camera)),
      clock_(clock),
      message_(baxter_camera_name(id)) {
  if (!camera_) throw std::invalid_argument("ImageServer: no camera for " + topic_);
  streams_ = Streams::of(participant, request_topic);
  topic_entity_ = camera_dds::topic(participant.get(), sensor_msgs_msg_dds__Image__desc, topic_);
  const DdsQos qos = camera_dds::image_qos();
  writer_ = DdsEntity(dds_check(dds_create_writer(participant.get(), topic_entity_.get(), qos.get(), nullptr),
                                topic_.c_str()));
}

ImageServer::~ImageServer() {
  stop();
}

void ImageServer::start() {
  if (thread_.joinable() || stop_.load()) return;
  thread_ = std::thread([this] { run(); });
}

void ImageServer::stop() noexcept {
  stop_.store(true, std::memory_order_release);
  camera_->close();
  if (thread_.joinable()) thread_.join();
  streaming_.store(false);
}

ImageServerStats ImageServer::stats() const noexcept {
  ImageServerStats s;
  s.published = published_.load(std::memory_order_relaxed);
  s.write_errors = write_errors_.load(std::memory_order_relaxed);
  s.grab_failures = grab_failures_.load(std::memory_order_relaxed);
  s.refused = streams_->refusals(id_);
  s.streaming = streaming_.load(std::memory_order_relaxed);
  return s;
}

void ImageServer::run() noexcept {
  using namespace std::chrono_literals;
  try {
    while (!stop_.load(std::memory_order_acquire)) {
      const bool may = streams_->may_stream(id_);
      streaming_.store(may, std::memory_order_relaxed);
      if (!may) {
        std::this_thread::sleep_for(10ms);
        continue;
      }
      double capture_t = 0.0;
      if (!camera_->grab(frame_, capture_t)) {
        if (stop_.load(std::memory_order_acquire)) break;
        grab_failures_.fetch_add(1, std::memory_order_relaxed);
        std::this_thread::sleep_for(10ms);
        continue;
      }
      const auto stamp = monotonic_to_stamp(clock_.monotonic_at(capture_t), DaemonClock::realtime_ns(),
                                            DaemonClock::monotonic_ns());
      if (!message_.set(frame_, stamp)) {
        grab_failures_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      // The request may have changed while the camera exposed: a camera no longer asked for
      // sends nothing more, so the limit holds frame by frame.
      if (!streams_->may_stream(id_)) continue;
      if (dds_write(writer_.get(), &message_.sample()) < 0) {
        write_errors_.fetch_add(1, std::memory_order_relaxed);
      } else {
        published_.fetch_add(1, std::memory_order_relaxed);
      }
    }
  } catch (...) {
    // A camera that throws (out of memory) ends this server only; stats() shows it stopped.
    grab_failures_.fetch_add(1, std::memory_order_relaxed);
  }
  streaming_.store(false, std::memory_order_relaxed);
}

}  // namespace valved
