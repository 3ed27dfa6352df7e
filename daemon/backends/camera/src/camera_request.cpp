#include "daemon/backends/camera/camera_request.hpp"

#include <array>
#include <cstring>

#include "camera_dds.hpp"
#include "daemon/backends/daemon_clock.hpp"
#include "daemon/dds/dds_error.hpp"
#include "ros2.h"

namespace valved {

namespace {

constexpr std::array<const char*, fsm::kCameras> kNames{"head_camera", "left_hand_camera",
                                                        "right_hand_camera"};

}  // namespace

const char* baxter_camera_name(fsm::CameraId id) noexcept {
  return kNames[static_cast<std::size_t>(id)];
}

std::optional<fsm::CameraId> camera_from_name(const char* name) noexcept {
  if (name == nullptr) return std::nullopt;
  for (int c = 0; c < fsm::kCameras; ++c) {
    if (std::strcmp(name, kNames[static_cast<std::size_t>(c)]) == 0) return static_cast<fsm::CameraId>(c);
  }
  return std::nullopt;
}

CameraRequestWriter::CameraRequestWriter(const DdsParticipant& participant, const std::string& topic)
    : topic_(camera_dds::topic(participant.get(), valved_msgs_msg_dds__CameraRequest__desc, topic)) {
  const DdsQos qos = camera_dds::request_qos();
  writer_ = DdsEntity(dds_check(dds_create_writer(participant.get(), topic_.get(), qos.get(), nullptr),
                                "dds_create_writer(camera request)"));
  std::lock_guard lock(mutex_);
  (void)publish(0);  // a server that sees the writer sees what it asks for: nothing yet
}

bool CameraRequestWriter::set(fsm::CameraId id, bool wanted) noexcept {
  std::lock_guard lock(mutex_);
  const CameraMask old = wanted_.load(std::memory_order_relaxed);
  const CameraMask mask =
      wanted ? static_cast<CameraMask>(old | camera_bit(id)) : static_cast<CameraMask>(old & ~camera_bit(id));
  if (mask == old && failed_.load(std::memory_order_relaxed) == 0) return true;
  wanted_.store(mask, std::memory_order_relaxed);
  return publish(mask);
}

bool CameraRequestWriter::publish(CameraMask mask) noexcept {
  std::array<char*, fsm::kCameras> names{};
  std::uint32_t n = 0;
  for (int c = 0; c < fsm::kCameras; ++c) {
    // The sample only reads the names: the const_cast never leads to a write.
    if ((mask & (1u << c)) != 0) names[n++] = const_cast<char*>(kNames[static_cast<std::size_t>(c)]);
  }
  valved_msgs_msg_dds__CameraRequest_ msg{};
  const std::int64_t now = DaemonClock::realtime_ns();
  msg.header.stamp.sec = static_cast<std::int32_t>(now / 1'000'000'000);
  msg.header.stamp.nanosec = static_cast<std::uint32_t>(now % 1'000'000'000);
  msg.header.frame_id = const_cast<char*>("");
  msg.cameras._buffer = names.data();
  msg.cameras._length = n;
  msg.cameras._maximum = n;
  msg.cameras._release = false;
  if (dds_write(writer_.get(), &msg) < 0) {
    failed_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  failed_.store(0, std::memory_order_relaxed);
  published_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

CameraRequestReader::CameraRequestReader(const DdsParticipant& participant, const std::string& topic)
    : topic_(camera_dds::topic(participant.get(), valved_msgs_msg_dds__CameraRequest__desc, topic)) {
  const DdsQos qos = camera_dds::request_qos();
  reader_ = DdsEntity(dds_check(dds_create_reader(participant.get(), topic_.get(), qos.get(), nullptr),
                                "dds_create_reader(camera request)"));
}

CameraMask CameraRequestReader::requested() noexcept {
  constexpr int kBatch = 8;
  std::array<void*, kBatch> buf{};
  std::array<dds_sample_info_t, kBatch> info{};
  dds_return_t n = 0;
  while ((n = dds_take(reader_.get(), buf.data(), info.data(), kBatch, kBatch)) > 0) {
    for (dds_return_t i = 0; i < n; ++i) {
      const dds_sample_info_t& si = info[static_cast<std::size_t>(i)];
      if (!si.valid_data) continue;
      const auto& msg =
          *static_cast<const valved_msgs_msg_dds__CameraRequest_*>(buf[static_cast<std::size_t>(i)]);
      CameraMask mask = 0;
      for (std::uint32_t k = 0; k < msg.cameras._length; ++k) {
        if (const auto id = camera_from_name(msg.cameras._buffer[k])) mask |= camera_bit(*id);
      }
      Requester* slot = nullptr;
      for (Requester& r : requesters_) {
        if (r.writer == si.publication_handle) slot = &r;
      }
      for (Requester& r : requesters_) {
        if (slot == nullptr && r.writer == 0) slot = &r;
      }
      if (slot != nullptr) *slot = {si.publication_handle, mask};
      ++received_;
    }
    dds_return_loan(reader_.get(), buf.data(), n);
    if (n < kBatch) break;
  }
  // Only requesters whose writer is still there count.
  std::array<dds_instance_handle_t, kMaxRequesters> alive{};
  const dds_return_t m = dds_get_matched_publications(reader_.get(), alive.data(), alive.size());
  CameraMask requested = 0;
  for (Requester& r : requesters_) {
    if (r.writer == 0) continue;
    bool matched = false;
    for (dds_return_t k = 0; k < m && k < kMaxRequesters; ++k)
      matched = matched || alive[static_cast<std::size_t>(k)] == r.writer;
    if (matched) {
      requested |= r.mask;
    } else {
      r = {};
    }
  }
  return requested;
}

}  // namespace valved
