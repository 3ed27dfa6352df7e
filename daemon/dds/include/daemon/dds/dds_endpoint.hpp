#pragma once
/// The daemon's DDS endpoint: one thread of normal priority that publishes the control core's
/// status at a fixed rate (and the ROS-facing joint_states / valve_pose with it), publishes
/// events as they come, validates received commands, acknowledges each one and queues the
/// accepted ones for the control core. The control thread only calls offer_status, push_event
/// and pop_command, which are wait-free and never allocate: dds_write stays on this thread.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "daemon/config/config.hpp"
#include "daemon/dds/dds_command_rules.hpp"
#include "daemon/dds/dds_messages.hpp"
#include "daemon/dds/operator_command.hpp"
#include "daemon/dds/status_event.hpp"
#include "daemon/dds/status_snapshot.hpp"

namespace valved {

/// Decides a command on the DDS thread: a reason to reject it, or nothing to accept it.
/// latest is nullptr until the control core offered a first snapshot.
using CommandValidator =
    std::function<std::optional<std::string>(const Command&, const StatusSnapshot* latest)>;

struct DdsEndpointOptions {
  DdsConfig dds;               ///< domain, Cyclone XML, robot id, status rate
  CommandRules rules;          ///< used by the default validator
  CommandValidator validator;  ///< empty: validate_command(command, rules, latest)
  std::array<std::string, kRosJointCount> joint_names = baxter_joint_names();
  std::string frame_id = "base";  ///< frame of rt/valved/valve_pose
  double event_poll_s = 0.002;    ///< how often queued events are looked for [s]
};

/// Accepted commands waiting for the control core; one more is rejected "command queue full".
inline constexpr std::size_t kDdsCommandCapacity = 64;
/// Events waiting for the DDS thread; push_event drops (and counts) past this.
inline constexpr std::size_t kDdsEventCapacity = 256;

/// Counters of the endpoint, readable from any thread.
struct DdsEndpointStats {
  std::uint64_t status_published = 0;
  std::uint64_t events_published = 0;
  std::uint64_t events_dropped = 0;  ///< push_event found the queue full
  std::uint64_t commands_accepted = 0;
  std::uint64_t commands_rejected = 0;
  std::uint64_t write_errors = 0;
};

class DdsEndpoint {
 public:
  /// Creates the participant, topics, readers and writers, and starts the thread.
  /// Throws DdsError (or ConfigError-like std::invalid_argument for a bad rate).
  explicit DdsEndpoint(DdsEndpointOptions options);
  /// Stops the thread; the status instance is unregistered, so readers see the robot go.
  ~DdsEndpoint();
  DdsEndpoint(const DdsEndpoint&) = delete;
  DdsEndpoint& operator=(const DdsEndpoint&) = delete;

  /// The control core's newest snapshot; the DDS thread publishes the latest one at the
  /// configured rate. Wait-free, RT-safe.
  void offer_status(const StatusSnapshot& snapshot) noexcept;
  /// Queues an event for publication. Wait-free, RT-safe. False (and counted) when full.
  bool push_event(const Event& event) noexcept;
  /// Next accepted command, oldest first. Wait-free, RT-safe.
  bool pop_command(Command& out) noexcept;

  DdsEndpointStats stats() const noexcept;
  /// Empty while the thread runs; else why it stopped (a DDS error caught at the boundary).
  std::string failure() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace valved
