#pragma once
/// The operator's side of the DDS interface (valvectl, tests, benches): reads status and
/// events of one robot or of all on the domain, and sends commands, waiting for their
/// acknowledgement. A command is written only once its writer and the acknowledgement reader
/// are matched with the very participant that publishes the robot's status, so nothing is
/// sent into the void while discovery is still under way.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/config/config.hpp"
#include "daemon/dds/dds_messages.hpp"
#include "daemon/dds/dds_participant.hpp"
#include "daemon/dds/dds_topic.hpp"

namespace valved {

/// One robot's status as received.
struct RobotStatus {
  std::string robot_id;
  StatusSnapshot snapshot;
  std::uint64_t serial = 0;  ///< counts this robot's status samples
  std::uint64_t commands_accepted = 0;
  std::uint64_t commands_rejected = 0;
  bool alive = true;                      ///< false once its daemon left the domain
  std::int64_t source_ns = 0;             ///< when the daemon wrote it (DDS source timestamp)
  std::int64_t received_ns = 0;           ///< when this client took it (CLOCK_REALTIME)
  dds_instance_handle_t publication = 0;  ///< the writer it came from
};

struct RobotEvent {
  std::string robot_id;
  std::uint64_t serial = 0;
  Event event;
};

enum class CommandOutcome { kAccepted, kRejected, kNoDaemon };

struct CommandReply {
  CommandOutcome outcome = CommandOutcome::kNoDaemon;
  std::string reason;  ///< the daemon's, or why there was no answer
};

class DdsClient {
 public:
  /// Joins the domain of config (loopback configuration, see DdsParticipant). Throws DdsError.
  explicit DdsClient(const DdsConfig& config);

  /// Newest status of robot_id (of the only robot when empty: any one), waiting up to timeout_s.
  std::optional<RobotStatus> status(std::string_view robot_id, double timeout_s);
  /// Every robot whose daemon is alive, after waiting wait_s for discovery. Sorted by id.
  std::vector<RobotStatus> robots(double wait_s);
  /// Sends command to robot_id and waits for its acknowledgement; kNoDaemon after timeout_s.
  CommandReply send(std::string_view robot_id, const Command& command, double timeout_s);
  /// Next event of robot_id (any robot when empty), up to timeout_s.
  std::optional<RobotEvent> next_event(std::string_view robot_id, double timeout_s);

  /// A fresh command id (random, so several operators do not collide).
  static std::uint64_t new_command_id();

 private:
  void take_status();
  bool matched_with(dds_instance_handle_t status_publication, double deadline_s);

  DdsParticipant participant_;
  DdsTopic status_topic_, event_topic_, command_topic_, ack_topic_;
  DdsReader<valved_msg_Status> status_reader_;
  DdsReader<valved_msg_Event> event_reader_;
  DdsReader<valved_msg_Ack> ack_reader_;
  DdsWriter<valved_msg_Command> command_writer_;
  std::map<std::string, RobotStatus, std::less<>> robots_;
  std::vector<RobotEvent> event_backlog_;
};

}  // namespace valved
