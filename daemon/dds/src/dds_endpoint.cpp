#include "daemon/dds/dds_endpoint.hpp"

#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <time.h>

#include "daemon/dds/dds_participant.hpp"
#include "daemon/dds/dds_topic.hpp"
#include "rt/latest_value.hpp"
#include "rt/nothrow_copy.hpp"
#include "rt/spsc_queue.hpp"

namespace valved {
namespace {

std::int64_t realtime_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

}  // namespace

struct DdsEndpoint::Impl {
  explicit Impl(DdsEndpointOptions o)
      : options(std::move(o)),
        participant(options.dds),
        status_topic(participant, valved_msg_Status_desc, kStatusTopic, DdsTopicKind::kStatus),
        event_topic(participant, valved_msg_Event_desc, kEventTopic, DdsTopicKind::kEvent),
        command_topic(participant, valved_msg_Command_desc, kCommandTopic, DdsTopicKind::kCommand),
        ack_topic(participant, valved_msg_Ack_desc, kAckTopic, DdsTopicKind::kAck),
        joint_topic(participant, sensor_msgs_msg_dds__JointState__desc, kRosJointStatesTopic,
                    DdsTopicKind::kRos),
        pose_topic(participant, geometry_msgs_msg_dds__PoseStamped__desc, kRosValvePoseTopic,
                   DdsTopicKind::kRos),
        status_writer(status_topic),
        event_writer(event_topic),
        ack_writer(ack_topic),
        joint_writer(joint_topic),
        pose_writer(pose_topic),
        command_reader(command_topic),
        joint_sample(options.joint_names),
        pose_sample(options.frame_id) {
    if (!validator_or_default()) throw std::invalid_argument("no validator");
  }

  bool validator_or_default() {
    if (!options.validator) {
      const CommandRules rules = options.rules;
      options.validator = [rules](const Command& c, const StatusSnapshot* latest) {
        return validate_command(c, rules, latest);
      };
    }
    return static_cast<bool>(options.validator);
  }

  void run() {
    try {
      loop();
    } catch (const std::exception& e) {
      std::lock_guard lock(failure_mutex);
      failure = e.what();
    }
  }

  void loop() {
    using Clock = std::chrono::steady_clock;
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(1.0 / options.dds.status_rate_hz));
    auto next_status = Clock::now();
    while (running.load(std::memory_order_acquire)) {
      const auto now = Clock::now();
      const double until_status = std::chrono::duration<double>(next_status - now).count();
      const double wait_s = std::max(0.0, std::min(until_status, options.event_poll_s));
      if (wait_s > 0 && command_reader.wait(wait_s)) handle_commands();
      take_latest();
      publish_events();
      if (Clock::now() >= next_status) {
        publish_status();
        next_status += period;
        // After a stall, resume the rate from now rather than publish a burst.
        if (next_status < Clock::now()) next_status = Clock::now() + period;
      }
    }
  }

  void handle_commands() {
    // Newest snapshot first: the state the validator judges must be current.
    take_latest();
    command_reader.take([this](const valved_msg_Command& m, const dds_sample_info_t& info) {
      if (!info.valid_data) return;
      if (options.dds.robot_id != std::string_view(m.robot_id, ::strnlen(m.robot_id, sizeof m.robot_id)))
        return;
      Command c;
      std::optional<std::string> reason;
      if (!from_dds(m, c)) {
        c.id = m.command_id;
        reason = "malformed command";
      } else {
        reason = options.validator(c, have_latest ? &latest : nullptr);
      }
      if (!reason && !commands.try_push(c)) reason = "command queue full";
      if (reason) {
        rejected.fetch_add(1, std::memory_order_relaxed);
        Event e;
        e.kind = EventKind::kCommandRejected;
        e.stamp_ns = realtime_ns();
        e.from_state = have_latest ? latest.state : NameString();
        e.to_state = e.from_state;
        e.reason.assign(std::string(to_string(c.kind)) + " rejected: " + *reason);
        e.valve = c.kind == CommandKind::kTarget && c.target_count > 0 ? c.targets[0].valve : c.valve;
        e.command_id = c.id;
        write_event(e);
      } else {
        accepted.fetch_add(1, std::memory_order_relaxed);
      }
      valved_msg_Ack ack{};
      std::memcpy(ack.robot_id, m.robot_id, sizeof ack.robot_id);
      ack.robot_id[sizeof ack.robot_id - 1] = '\0';
      ack.command_id = m.command_id;
      ack.accepted = !reason;
      ReasonString r(reason ? std::string_view(*reason) : std::string_view("accepted"));
      std::memcpy(ack.reason, r.chars, sizeof ack.reason);
      if (ack_writer.write(ack) < 0) write_errors.fetch_add(1, std::memory_order_relaxed);
    });
  }

  void take_latest() {
    std::uint64_t seq = 0;
    const auto& newest = latest_box.peek(&seq);
    if (seq == 0 || seq == latest_seq) return;  // nothing offered yet, or nothing new
    latest_seq = seq;
    latest = newest.value;
    have_latest = true;
  }

  void write_event(Event& e) {
    if (e.stamp_ns == 0) e.stamp_ns = realtime_ns();
    valved_msg_Event m{};
    to_dds(e, options.dds.robot_id, ++event_serial, m);
    if (event_writer.write(m) < 0) {
      write_errors.fetch_add(1, std::memory_order_relaxed);
    } else {
      events_published.fetch_add(1, std::memory_order_relaxed);
    }
  }

  void publish_events() {
    Event e;
    while (events.try_pop(e)) write_event(e);
  }

  void publish_status() {
    if (!have_latest) return;
    to_dds(latest, options.dds.robot_id, status_sample);
    status_sample.msg.serial = ++status_serial;
    status_sample.msg.commands_accepted = accepted.load(std::memory_order_relaxed);
    status_sample.msg.commands_rejected = rejected.load(std::memory_order_relaxed);
    bool ok = status_writer.write(status_sample.msg) >= 0;
    joint_sample.fill(latest);
    ok = joint_writer.write(joint_sample.msg()) >= 0 && ok;
    if (latest.filtered.valid) {
      pose_sample.fill(latest);
      ok = pose_writer.write(pose_sample.msg()) >= 0 && ok;
    }
    if (ok) {
      status_published.fetch_add(1, std::memory_order_relaxed);
    } else {
      write_errors.fetch_add(1, std::memory_order_relaxed);
    }
  }

  DdsEndpointOptions options;
  DdsParticipant participant;
  DdsTopic status_topic, event_topic, command_topic, ack_topic, joint_topic, pose_topic;
  DdsWriter<valved_msg_Status> status_writer;
  DdsWriter<valved_msg_Event> event_writer;
  DdsWriter<valved_msg_Ack> ack_writer;
  DdsWriter<sensor_msgs_msg_dds__JointState_> joint_writer;
  DdsWriter<geometry_msgs_msg_dds__PoseStamped_> pose_writer;
  DdsReader<valved_msg_Command> command_reader;

  rt::SpscQueue<Command, kDdsCommandCapacity> commands;  // DDS thread -> control thread
  rt::SpscQueue<Event, kDdsEventCapacity> events;        // control thread -> DDS thread
  rt::LatestValue<rt::NothrowCopy<StatusSnapshot>> latest_box;

  // DDS thread only.
  std::uint64_t latest_seq = 0;  // sequence of latest_box last taken (0: none yet)
  StatusSnapshot latest;
  bool have_latest = false;
  DdsStatusSample status_sample;
  RosJointStateSample joint_sample;
  RosValvePoseSample pose_sample;
  std::uint64_t status_serial = 0;
  std::uint64_t event_serial = 0;

  std::atomic<bool> running{true};
  std::atomic<std::uint64_t> status_published{0}, events_published{0}, events_dropped{0}, accepted{0},
      rejected{0}, write_errors{0};
  mutable std::mutex failure_mutex;
  std::string failure;
  std::thread thread;
};

DdsEndpoint::DdsEndpoint(DdsEndpointOptions options) {
  if (!(options.dds.status_rate_hz > 0.0) || !std::isfinite(options.dds.status_rate_hz)) {
    throw std::invalid_argument("dds.status_rate_hz must be > 0");
  }
  if (!(options.event_poll_s > 0.0)) throw std::invalid_argument("event_poll_s must be > 0");
  impl_ = std::make_unique<Impl>(std::move(options));
  impl_->thread = std::thread([this] { impl_->run(); });
}

DdsEndpoint::~DdsEndpoint() {
  impl_->running.store(false, std::memory_order_release);
  if (impl_->thread.joinable()) impl_->thread.join();
}

void DdsEndpoint::offer_status(const StatusSnapshot& snapshot) noexcept {
  impl_->latest_box.write(snapshot);
}

bool DdsEndpoint::push_event(const Event& event) noexcept {
  if (impl_->events.try_push(event)) return true;
  impl_->events_dropped.fetch_add(1, std::memory_order_relaxed);
  return false;
}

bool DdsEndpoint::pop_command(Command& out) noexcept {
  return impl_->commands.try_pop(out);
}

DdsEndpointStats DdsEndpoint::stats() const noexcept {
  DdsEndpointStats s;
  s.status_published = impl_->status_published.load(std::memory_order_relaxed);
  s.events_published = impl_->events_published.load(std::memory_order_relaxed);
  s.events_dropped = impl_->events_dropped.load(std::memory_order_relaxed);
  s.commands_accepted = impl_->accepted.load(std::memory_order_relaxed);
  s.commands_rejected = impl_->rejected.load(std::memory_order_relaxed);
  s.write_errors = impl_->write_errors.load(std::memory_order_relaxed);
  return s;
}

std::string DdsEndpoint::failure() const {
  std::lock_guard lock(impl_->failure_mutex);
  return impl_->failure;
}

}  // namespace valved
