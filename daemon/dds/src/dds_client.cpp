#include "daemon/dds/dds_client.hpp"

#include <algorithm>
#include <cstring>
#include <random>

#include <time.h>

namespace valved {
namespace {

double monotonic_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

template <std::size_t N>
std::string_view chars(const char (&s)[N]) {
  return {s, ::strnlen(s, N)};
}

// The participant GUID behind a matched endpoint, or nullopt when it is gone.
std::optional<dds_guid_t> participant_of(dds_builtintopic_endpoint_t* e) {
  if (e == nullptr) return std::nullopt;
  const dds_guid_t g = e->participant_key;
  dds_builtintopic_free_endpoint(e);
  return g;
}

bool same(const dds_guid_t& a, const dds_guid_t& b) {
  return std::memcmp(a.v, b.v, sizeof a.v) == 0;
}

}  // namespace

DdsClient::DdsClient(const DdsConfig& config)
    : participant_(config),
      status_topic_(participant_, valved_msg_Status_desc, kStatusTopic, DdsTopicKind::kStatus),
      event_topic_(participant_, valved_msg_Event_desc, kEventTopic, DdsTopicKind::kEvent),
      command_topic_(participant_, valved_msg_Command_desc, kCommandTopic, DdsTopicKind::kCommand),
      ack_topic_(participant_, valved_msg_Ack_desc, kAckTopic, DdsTopicKind::kAck),
      status_reader_(status_topic_),
      event_reader_(event_topic_),
      ack_reader_(ack_topic_),
      command_writer_(command_topic_) {}

std::uint64_t DdsClient::new_command_id() {
  static std::mt19937_64 rng{std::random_device{}() ^ static_cast<std::uint64_t>(realtime_ns())};
  std::uint64_t id = 0;
  while (id == 0) id = rng();
  return id;
}

void DdsClient::take_status() {
  status_reader_.take([this](const valved_msg_Status& m, const dds_sample_info_t& info) {
    if (!info.valid_data) {
      // Dispose/unregister: the key fields are valid; the robot left.
      auto it = robots_.find(chars(m.robot_id));
      if (it != robots_.end() && info.instance_state != DDS_IST_ALIVE) it->second.alive = false;
      return;
    }
    RobotStatus& r = robots_[std::string(chars(m.robot_id))];
    r.robot_id = std::string(chars(m.robot_id));
    from_dds(m, r.snapshot);
    r.serial = m.serial;
    r.commands_accepted = m.commands_accepted;
    r.commands_rejected = m.commands_rejected;
    r.alive = info.instance_state == DDS_IST_ALIVE;
    r.source_ns = info.source_timestamp;
    r.received_ns = realtime_ns();
    r.publication = info.publication_handle;
  });
}

std::optional<RobotStatus> DdsClient::status(std::string_view robot_id, double timeout_s) {
  const double deadline = monotonic_s() + timeout_s;
  for (;;) {
    take_status();
    if (robot_id.empty()) {
      for (const auto& [id, r] : robots_) {
        if (r.alive) return r;
      }
    } else if (auto it = robots_.find(robot_id); it != robots_.end() && it->second.alive) {
      return it->second;
    }
    const double left = deadline - monotonic_s();
    if (left <= 0) return std::nullopt;
    status_reader_.wait(std::min(left, 0.05));
  }
}

std::vector<RobotStatus> DdsClient::robots(double wait_s) {
  const double deadline = monotonic_s() + wait_s;
  while (monotonic_s() < deadline) {
    take_status();
    status_reader_.wait(std::min(0.05, std::max(0.0, deadline - monotonic_s())));
  }
  take_status();
  std::vector<RobotStatus> out;
  for (const auto& [id, r] : robots_) {
    if (r.alive) out.push_back(r);
  }
  return out;
}

bool DdsClient::matched_with(dds_instance_handle_t status_publication, double deadline_s) {
  const auto daemon =
      participant_of(dds_get_matched_publication_data(status_reader_.get(), status_publication));
  if (!daemon) return false;
  for (;;) {
    bool writer_ok = false;
    bool reader_ok = false;
    dds_instance_handle_t handles[64];
    const dds_return_t ns = dds_get_matched_subscriptions(command_writer_.get(), handles, 64);
    for (dds_return_t i = 0; i < ns && i < 64 && !writer_ok; ++i) {
      const auto p = participant_of(dds_get_matched_subscription_data(command_writer_.get(), handles[i]));
      writer_ok = p && same(*p, *daemon);
    }
    const dds_return_t np = dds_get_matched_publications(ack_reader_.get(), handles, 64);
    for (dds_return_t i = 0; i < np && i < 64 && !reader_ok; ++i) {
      const auto p = participant_of(dds_get_matched_publication_data(ack_reader_.get(), handles[i]));
      reader_ok = p && same(*p, *daemon);
    }
    if (writer_ok && reader_ok) return true;
    if (monotonic_s() >= deadline_s) return false;
    dds_sleepfor(DDS_MSECS(2));
  }
}

CommandReply DdsClient::send(std::string_view robot_id, const Command& command, double timeout_s) {
  const double deadline = monotonic_s() + timeout_s;
  const auto st = status(robot_id, timeout_s);
  if (!st) return {CommandOutcome::kNoDaemon, "no status from robot '" + std::string(robot_id) + "'"};
  if (!matched_with(st->publication, deadline)) {
    return {CommandOutcome::kNoDaemon, "robot '" + st->robot_id + "' does not take commands"};
  }
  DdsCommandSample sample;
  to_dds(command, st->robot_id, sample);
  if (const dds_return_t rc = command_writer_.write(sample.msg); rc < 0) {
    return {CommandOutcome::kNoDaemon, std::string("write failed: ") + dds_strretcode(rc)};
  }
  std::optional<CommandReply> reply;
  while (!reply) {
    ack_reader_.take([&](const valved_msg_Ack& a, const dds_sample_info_t& info) {
      if (!info.valid_data || a.command_id != command.id || chars(a.robot_id) != st->robot_id) return;
      reply = CommandReply{a.accepted ? CommandOutcome::kAccepted : CommandOutcome::kRejected,
                           std::string(chars(a.reason))};
    });
    if (reply) break;
    const double left = deadline - monotonic_s();
    if (left <= 0) return {CommandOutcome::kNoDaemon, "no acknowledgement within the timeout"};
    ack_reader_.wait(left);
  }
  return *reply;
}

std::optional<RobotEvent> DdsClient::next_event(std::string_view robot_id, double timeout_s) {
  const double deadline = monotonic_s() + timeout_s;
  for (;;) {
    event_reader_.take([&](const valved_msg_Event& m, const dds_sample_info_t& info) {
      if (!info.valid_data) return;
      if (!robot_id.empty() && chars(m.robot_id) != robot_id) return;
      RobotEvent e;
      e.robot_id = std::string(chars(m.robot_id));
      e.serial = m.serial;
      from_dds(m, e.event);
      event_backlog_.push_back(std::move(e));
    });
    if (!event_backlog_.empty()) {
      RobotEvent e = std::move(event_backlog_.front());
      event_backlog_.erase(event_backlog_.begin());
      return e;
    }
    const double left = deadline - monotonic_s();
    if (left <= 0) return std::nullopt;
    event_reader_.wait(left);
  }
}

}  // namespace valved
