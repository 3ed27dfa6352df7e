#pragma once
/// The camera request: which cameras the daemon wants streamed now, so that over DDS it asks
/// Baxter only for what the current step needs (Baxter streams two cameras at most). Topic
/// CamerasConfig::request_topic ("rt/valved/camera_request"), type valved_msgs CameraRequest_
/// (idl/ros2.idl: a header and the cameras by Baxter's names), reliable, keep-last 1,
/// transient-local: a server that starts late gets the current request at once. Each requester's
/// newest request stands while its writer is matched: one that is gone (a daemon that died)
/// requests nothing. The serving side applies CameraStreamRule to the union of them.

#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

#include "daemon/backends/camera/camera_stream_rule.hpp"
#include "daemon/dds/dds_entity.hpp"
#include "daemon/dds/dds_participant.hpp"
#include "fsm/camera_observation.hpp"

namespace valved {

/// Baxter's name of a camera: "head_camera", "left_hand_camera", "right_hand_camera".
const char* baxter_camera_name(fsm::CameraId id) noexcept;
/// The camera of such a name; none for any other.
std::optional<fsm::CameraId> camera_from_name(const char* name) noexcept;

/// The daemon's side: publishes the wanted set whenever it changes (and the empty set at once).
/// Thread-safe: each camera thread sets its own camera.
class CameraRequestWriter {
 public:
  /// Throws DdsError. The participant must outlive the writer.
  CameraRequestWriter(const DdsParticipant& participant, const std::string& topic);
  /// Wants or no longer wants camera `id`; publishes when that changes the set. False when the
  /// write failed (counted; the next change publishes the whole set again).
  bool set(fsm::CameraId id, bool wanted) noexcept;
  CameraMask wanted() const noexcept { return wanted_.load(std::memory_order_relaxed); }
  /// Requests published so far (the initial empty one included).
  std::uint64_t published() const noexcept { return published_.load(std::memory_order_relaxed); }

 private:
  bool publish(CameraMask mask) noexcept;
  DdsEntity topic_, writer_;
  std::mutex mutex_;  // one write at a time, in the order of the changes
  std::atomic<CameraMask> wanted_{0};
  std::atomic<std::uint64_t> published_{0}, failed_{0};
};

/// The serving side: the standing request. Not thread-safe (one owner, or under its lock).
class CameraRequestReader {
 public:
  /// Throws DdsError. The participant must outlive the reader.
  CameraRequestReader(const DdsParticipant& participant, const std::string& topic);
  /// The cameras requested now: the union of the newest request of each requester still
  /// matched. Unknown names are ignored. Never blocks.
  CameraMask requested() noexcept;
  /// Requests taken so far.
  std::uint64_t received() const noexcept { return received_; }

  static constexpr int kMaxRequesters = 8;  ///< more at once are not heard

 private:
  struct Requester {
    dds_instance_handle_t writer = 0;  // 0: free
    CameraMask mask = 0;
  };
  DdsEntity topic_, reader_;
  std::array<Requester, kMaxRequesters> requesters_{};
  std::uint64_t received_ = 0;
};

}  // namespace valved
