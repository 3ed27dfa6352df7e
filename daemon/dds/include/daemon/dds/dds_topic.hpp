#pragma once
/// Typed topics, writers and readers over Cyclone's C API for the idlc-generated sample types
/// T (valved_msg_Status, sensor_msgs_msg_dds__JointState_, ...). Set-up throws DdsError;
/// write/take/wait return values. Not RT-safe: dds_write allocates, keep it off the control thread.

#include <array>

#include <dds/dds.h>

#include "daemon/dds/dds_error.hpp"
#include "daemon/dds/dds_participant.hpp"
#include "daemon/dds/dds_qos.hpp"

namespace valved {

/// Topic names: ours under "valved/", the ROS-facing ones with ROS 2's "rt/" prefix.
inline constexpr const char* kStatusTopic = "valved/status";
inline constexpr const char* kEventTopic = "valved/events";
inline constexpr const char* kCommandTopic = "valved/command";
inline constexpr const char* kAckTopic = "valved/ack";
inline constexpr const char* kRosJointStatesTopic = "rt/valved/joint_states";
inline constexpr const char* kRosValvePoseTopic = "rt/valved/valve_pose";

class DdsTopic {
 public:
  DdsTopic(const DdsParticipant& participant, const dds_topic_descriptor_t& type, const char* name,
           DdsTopicKind kind)
      : participant_(participant.get()), kind_(kind) {
    const DdsQos qos = make_qos(kind);
    topic_ = DdsEntity(dds_check(dds_create_topic(participant_, &type, name, qos.get(), nullptr), name));
  }
  dds_entity_t get() const noexcept { return topic_.get(); }
  dds_entity_t participant() const noexcept { return participant_; }
  DdsTopicKind kind() const noexcept { return kind_; }

 private:
  dds_entity_t participant_;
  DdsTopicKind kind_;
  DdsEntity topic_;
};

template <class T>
class DdsWriter {
 public:
  explicit DdsWriter(const DdsTopic& topic) {
    const DdsQos qos = make_qos(topic.kind());
    writer_ = DdsEntity(dds_check(dds_create_writer(topic.participant(), topic.get(), qos.get(), nullptr),
                                  "dds_create_writer"));
  }
  /// Publishes one sample; DDS_RETCODE_OK or the error. Allocates: never on the control thread.
  dds_return_t write(const T& sample) noexcept { return dds_write(writer_.get(), &sample); }
  /// Number of readers currently matched.
  int matched() const noexcept {
    dds_publication_matched_status_t s{};
    return dds_get_publication_matched_status(writer_.get(), &s) < 0 ? 0 : static_cast<int>(s.current_count);
  }
  dds_entity_t get() const noexcept { return writer_.get(); }

 private:
  DdsEntity writer_;
};

template <class T>
class DdsReader {
 public:
  explicit DdsReader(const DdsTopic& topic) {
    const DdsQos qos = make_qos(topic.kind());
    reader_ = DdsEntity(dds_check(dds_create_reader(topic.participant(), topic.get(), qos.get(), nullptr),
                                  "dds_create_reader"));
    condition_ =
        DdsEntity(dds_check(dds_create_readcondition(reader_.get(), DDS_ANY_STATE), "readcondition"));
    waitset_ = DdsEntity(dds_check(dds_create_waitset(topic.participant()), "dds_create_waitset"));
    dds_check(dds_waitset_attach(waitset_.get(), condition_.get(), 0), "dds_waitset_attach");
  }

  /// Blocks until a sample (or instance change) is there to take, or timeout_s passes.
  /// True when there is something.
  bool wait(double timeout_s) const noexcept {
    const dds_duration_t t = timeout_s <= 0 ? 0 : static_cast<dds_duration_t>(timeout_s * 1e9);
    return dds_waitset_wait(waitset_.get(), nullptr, 0, t) > 0;
  }

  /// Takes (or, with peek, reads) up to kBatch samples and calls f(const T&, const
  /// dds_sample_info_t&) for each, valid or not (info.valid_data says). Returns how many, or
  /// a negative DDS_RETCODE. Samples are loaned: f must copy what it keeps.
  template <class F>
  int take(F&& f, bool peek = false) noexcept {
    std::array<void*, kBatch> buf{};
    std::array<dds_sample_info_t, kBatch> info{};
    const dds_return_t n = peek ? dds_read(reader_.get(), buf.data(), info.data(), kBatch, kBatch)
                                : dds_take(reader_.get(), buf.data(), info.data(), kBatch, kBatch);
    if (n <= 0) return n;
    for (dds_return_t i = 0; i < n; ++i) f(*static_cast<const T*>(buf[i]), info[i]);
    dds_return_loan(reader_.get(), buf.data(), n);
    return n;
  }

  /// Number of writers currently matched.
  int matched() const noexcept {
    dds_subscription_matched_status_t s{};
    return dds_get_subscription_matched_status(reader_.get(), &s) < 0 ? 0 : static_cast<int>(s.current_count);
  }
  dds_entity_t get() const noexcept { return reader_.get(); }

 private:
  static constexpr int kBatch = 32;
  DdsEntity reader_;
  DdsEntity condition_;
  DdsEntity waitset_;
};

}  // namespace valved
