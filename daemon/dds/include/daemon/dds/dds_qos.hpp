#pragma once
/// The QoS of each valved topic, in one place so every reader and writer of a topic agree.
///   status   reliable, keep-last 1 per robot, transient-local: a late `valvectl status` gets the
///            newest snapshot at once, and a daemon's instance goes not-alive when it dies.
///   events   reliable, keep-last 64 per robot, volatile: `watch` shows what happens from now.
///   commands reliable, keep-all, volatile: nothing an operator sends is dropped for lack of room.
///   acks     reliable, keep-all, volatile.
///   ros      reliable, keep-last 1, volatile, XCDR1: what ROS 2 tools expect of sensor topics.

#include <memory>

#include <dds/dds.h>

namespace valved {

enum class DdsTopicKind { kStatus, kEvent, kCommand, kAck, kRos };

struct DdsQosDeleter {
  void operator()(dds_qos_t* q) const noexcept { dds_delete_qos(q); }
};
using DdsQos = std::unique_ptr<dds_qos_t, DdsQosDeleter>;

/// A fresh QoS object for readers and writers of that kind of topic.
DdsQos make_qos(DdsTopicKind kind);

}  // namespace valved
