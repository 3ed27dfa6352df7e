// dds_probe: a participant that does what an intruder would, in a process of its own. For
// --duration seconds it reads valved/status and valved/ack and writes a stop command every
// 50 ms without waiting for any match, then prints what got through:
//   dds_probe --config FILE --robot ID --duration S
//   status N acks M written K     (exit 0; 2 on bad usage or a participant Cyclone refused)
// With DDS Security in the configuration it joins with that identity, without it unsecured.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "daemon/config/config.hpp"
#include "daemon/dds/dds_client.hpp"
#include "daemon/dds/dds_messages.hpp"
#include "daemon/dds/dds_participant.hpp"
#include "daemon/dds/dds_topic.hpp"

namespace {

int probe(const std::string& config_path, const std::string& robot, double duration_s) {
  const valved::Config config = valved::load_config(config_path);
  valved::DdsParticipant participant(config.dds);
  valved::DdsTopic status_topic(participant, valved_msg_Status_desc, valved::kStatusTopic,
                                valved::DdsTopicKind::kStatus);
  valved::DdsTopic command_topic(participant, valved_msg_Command_desc, valved::kCommandTopic,
                                 valved::DdsTopicKind::kCommand);
  valved::DdsTopic ack_topic(participant, valved_msg_Ack_desc, valved::kAckTopic, valved::DdsTopicKind::kAck);
  valved::DdsReader<valved_msg_Status> status_reader(status_topic);
  valved::DdsReader<valved_msg_Ack> ack_reader(ack_topic);
  valved::DdsWriter<valved_msg_Command> command_writer(command_topic);

  long status = 0, acks = 0, written = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
  while (std::chrono::steady_clock::now() < end) {
    valved::Command c;
    c.id = valved::DdsClient::new_command_id();
    c.kind = valved::CommandKind::kStop;
    valved::DdsCommandSample sample;
    valved::to_dds(c, robot, sample);
    if (command_writer.write(sample.msg) >= 0) ++written;
    status_reader.take([&](const valved_msg_Status& m, const dds_sample_info_t& info) {
      if (info.valid_data && robot == std::string(m.robot_id, ::strnlen(m.robot_id, sizeof m.robot_id)))
        ++status;
    });
    ack_reader.take([&](const valved_msg_Ack&, const dds_sample_info_t& info) {
      if (info.valid_data) ++acks;
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::printf("status %ld acks %ld written %ld\n", status, acks, written);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config, robot;
  double duration_s = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--config") {
      config = argv[i + 1];
    } else if (a == "--robot") {
      robot = argv[i + 1];
    } else if (a == "--duration") {
      duration_s = std::atof(argv[i + 1]);
    }
  }
  if (config.empty() || robot.empty() || !(duration_s > 0)) {
    std::fprintf(stderr, "usage: dds_probe --config FILE --robot ID --duration S\n");
    return 2;
  }
  try {
    return probe(config, robot, duration_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dds_probe: %s\n", e.what());
    return 2;
  }
}
