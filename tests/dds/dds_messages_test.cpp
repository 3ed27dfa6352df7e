// Conversions between valved's plain structs and the DDS samples, the command rules, and the
// ROS 2-facing samples' serialized bytes against the ROS 2 layout (XCDR1) built by hand.
#include "daemon/dds/dds_messages.hpp"

#include <chrono>
#include <cstring>
#include <thread>
#include <vector>

#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>

#include "daemon/dds/dds_command_rules.hpp"
#include "daemon/dds/dds_participant.hpp"
#include "daemon/dds/dds_topic.hpp"

namespace {

using valved::Command;
using valved::CommandKind;
using valved::StatusSnapshot;

valved::DdsConfig test_dds_config() {
  valved::DdsConfig c;
  c.config = VALVED_SOURCE_DIR "/etc/cyclonedds-loopback.xml";
  return c;
}

TEST(DdsMessages, StatusRoundTripsThroughTheSample) {
  StatusSnapshot s;
  s.stamp_ns = 1700000000123456789;
  s.simulator = true;
  s.state.assign("PoseEstimation");
  s.state_phase.assign("alignment_corrections/wrist_turn");
  s.previous_state.assign("ZoomCentralization");
  s.reason.assign("valve centred");
  s.has_target = true;
  s.target = {valved::ValveString("P1/V2"), kinematics::Direction::kCounterClockwise, 1.5};
  s.pending_count = 2;
  s.pending[0] = {valved::ValveString("P2/V1"), kinematics::Direction::kClockwise, 0.5};
  s.pending[1] = {valved::ValveString("P2/V4"), kinematics::Direction::kCounterClockwise, 3.0};
  s.active_arm = valved::ActiveArm::kRight;
  s.head_pan_rad = -0.4;
  for (std::size_t i = 0; i < 7; ++i) {
    s.left.position_rad[i] = 0.1 * static_cast<double>(i);
    s.right.command_rad_s[i] = -0.01 * static_cast<double>(i);
  }
  s.filtered.valid = true;
  s.filtered.p_base = {0.7, 0.1, 0.2};
  s.filtered.q_base = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  s.filtered.alpha_rad = 0.05;
  s.e_p_m = 0.0021;
  s.timing.missed_periods = 3;
  s.vision[1] = {120, 41.5, 77.25, 4};
  s.rt.priority = 80;
  s.rt.message.assign("SCHED_FIFO 80 refused: EPERM");
  s.fault_count = 2;
  s.faults[0].assign("StaleMeasurement");
  s.faults[1].assign("JointLimit");

  valved::DdsStatusSample sample;
  valved::to_dds(s, "baxter", sample);
  EXPECT_STREQ(sample.msg.robot_id, "baxter");
  StatusSnapshot back;
  valved::from_dds(sample.msg, back);
  EXPECT_EQ(back.state.view(), "PoseEstimation");
  EXPECT_EQ(back.state_phase.view(), "alignment_corrections/wrist_turn");
  EXPECT_EQ(back.previous_state.view(), "ZoomCentralization");
  EXPECT_EQ(back.reason.view(), "valve centred");
  ASSERT_EQ(back.pending_count, 2);
  EXPECT_EQ(back.pending[1].valve.view(), "P2/V4");
  EXPECT_EQ(back.pending[1].direction, kinematics::Direction::kCounterClockwise);
  EXPECT_EQ(back.target.angle_rad, 1.5);
  EXPECT_EQ(back.active_arm, valved::ActiveArm::kRight);
  EXPECT_EQ(back.left.position_rad[6], s.left.position_rad[6]);
  EXPECT_EQ(back.right.command_rad_s[3], s.right.command_rad_s[3]);
  EXPECT_TRUE(back.filtered.valid);
  EXPECT_NEAR(back.filtered.q_base.angularDistance(s.filtered.q_base), 0.0, 1e-12);
  EXPECT_EQ(back.timing.missed_periods, 3u);
  EXPECT_EQ(back.vision[1].results, 120u);
  EXPECT_DOUBLE_EQ(back.vision[1].p50_ms, 41.5);
  EXPECT_DOUBLE_EQ(back.vision[1].p99_ms, 77.25);
  EXPECT_EQ(back.vision[1].rejected, 4u);
  EXPECT_EQ(back.vision[0].results, 0u);
  EXPECT_EQ(back.rt.message.view(), "SCHED_FIFO 80 refused: EPERM");
  ASSERT_EQ(back.fault_count, 2);
  EXPECT_EQ(back.faults[1].view(), "JointLimit");
}

TEST(DdsMessages, MalformedCommandIsRefused) {
  valved::DdsCommandSample sample;
  Command c;
  c.kind = CommandKind::kTarget;
  c.target_count = 1;
  c.targets[0] = {valved::ValveString("P1/V1"), kinematics::Direction::kClockwise, 1.0};
  valved::to_dds(c, "baxter", sample);
  Command back;
  ASSERT_TRUE(valved::from_dds(sample.msg, back));
  EXPECT_EQ(back.targets[0].valve.view(), "P1/V1");
  sample.msg.kind = static_cast<valved_msg_CommandKind>(42);
  EXPECT_FALSE(valved::from_dds(sample.msg, back));
}

TEST(DdsMessages, FixedStringsTruncateInsteadOfOverflowing) {
  const std::string long_name(200, 'x');
  valved::NameString n(long_name);
  EXPECT_EQ(n.view().size(), valved::NameString::kCapacity);
}

class CommandRulesTest : public ::testing::Test {
 protected:
  CommandRulesTest() {
    rules.valves = {"P1/V1", "P1/V2"};
    state.state.assign("HeadSearch");
    state.simulator = true;
  }
  Command target(const char* valve, double angle_rad) {
    Command c;
    c.kind = CommandKind::kTarget;
    c.target_count = 1;
    c.targets[0] = {valved::ValveString(valve), kinematics::Direction::kClockwise, angle_rad};
    return c;
  }
  Command simple(CommandKind k) {
    Command c;
    c.kind = k;
    return c;
  }
  valved::CommandRules rules;
  StatusSnapshot state;
};

TEST_F(CommandRulesTest, RejectsUnknownValveAndAngleOutOfRange) {
  EXPECT_FALSE(valved::validate_command(target("P1/V2", 1.0), rules, &state));
  const auto unknown = valved::validate_command(target("P9/V9", 1.0), rules, &state);
  ASSERT_TRUE(unknown);
  EXPECT_NE(unknown->find("unknown valve P9/V9"), std::string::npos) << *unknown;
  const auto big = valved::validate_command(target("P1/V1", 7.0), rules, &state);
  ASSERT_TRUE(big);
  EXPECT_NE(big->find("out of range"), std::string::npos) << *big;
  EXPECT_TRUE(valved::validate_command(target("P1/V1", 0.0), rules, &state));
  EXPECT_TRUE(valved::validate_command(target("P1/V1", std::nan("")), rules, &state));
}

TEST_F(CommandRulesTest, StateDecidesPauseResumeAbort) {
  EXPECT_FALSE(valved::validate_command(simple(CommandKind::kPause), rules, &state));
  EXPECT_TRUE(valved::validate_command(simple(CommandKind::kResume), rules, &state));
  state.state.assign("paused");
  EXPECT_TRUE(valved::validate_command(simple(CommandKind::kPause), rules, &state));
  EXPECT_FALSE(valved::validate_command(simple(CommandKind::kResume), rules, &state));
  state.state.assign("Idle");
  EXPECT_TRUE(valved::validate_command(simple(CommandKind::kAbort), rules, &state));
  state.state.assign("FAULT");
  EXPECT_TRUE(valved::validate_command(target("P1/V1", 1.0), rules, &state));
  EXPECT_FALSE(valved::validate_command(simple(CommandKind::kStop), rules, &state));
  EXPECT_FALSE(valved::validate_command(simple(CommandKind::kStop), rules, nullptr));
  EXPECT_TRUE(valved::validate_command(simple(CommandKind::kPause), rules, nullptr));
}

TEST_F(CommandRulesTest, LightOnlyWithTheSimulator) {
  Command c = simple(CommandKind::kLight);
  c.valve.assign("P1/V1");
  EXPECT_FALSE(valved::validate_command(c, rules, &state));
  state.simulator = false;
  const auto r = valved::validate_command(c, rules, &state);
  ASSERT_TRUE(r);
  EXPECT_NE(r->find("simulator"), std::string::npos);
}

// XCDR1 little-endian writer: what a ROS 2 node on rmw_cyclonedds puts on the wire.
class Cdr {
 public:
  Cdr() { bytes_ = {0x00, 0x01, 0x00, 0x00}; }  // encapsulation CDR_LE, options 0
  void align(std::size_t n) {
    while ((bytes_.size() - 4) % n != 0) bytes_.push_back(0);
  }
  template <class T>
  void put(T v) {
    align(sizeof(T));
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  void str(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
  }
  std::vector<std::uint8_t> bytes() const {
    // Serialized sizes are padded to 4 bytes, with the padding count in the options field.
    std::vector<std::uint8_t> b = bytes_;
    const std::size_t pad = (4 - (b.size() % 4)) % 4;
    b.insert(b.end(), pad, 0);
    b[3] = static_cast<std::uint8_t>(pad);
    return b;
  }

 private:
  std::vector<std::uint8_t> bytes_;
};

template <class T>
std::vector<std::uint8_t> roundtrip_serialized(const dds_topic_descriptor_t& desc, const char* topic_name,
                                               const T& sample, std::string* type_name) {
  valved::DdsParticipant participant(test_dds_config());
  valved::DdsTopic topic(participant, desc, topic_name, valved::DdsTopicKind::kRos);
  valved::DdsReader<T> reader(topic);
  valved::DdsWriter<T> writer(topic);
  char name[256] = {};
  dds_get_type_name(topic.get(), name, sizeof name);
  *type_name = name;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (reader.matched() == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(writer.write(sample), DDS_RETCODE_OK);
  std::vector<std::uint8_t> out;
  while (out.empty() && std::chrono::steady_clock::now() < deadline) {
    reader.wait(0.1);
    ddsi_serdata* sd = nullptr;
    dds_sample_info_t info;
    if (dds_takecdr(reader.get(), &sd, 1, &info, DDS_ANY_STATE) == 1) {
      out.resize(ddsi_serdata_size(sd));
      ddsi_serdata_to_ser(sd, 0, out.size(), out.data());
      ddsi_serdata_unref(sd);
    }
  }
  return out;
}

TEST(RosFacing, JointStateBytesMatchTheRos2Layout) {
  StatusSnapshot s;
  s.stamp_ns = 1700000001'250000000;
  for (std::size_t i = 0; i < 7; ++i) {
    s.left.position_rad[i] = 0.25 * static_cast<double>(i);
    s.left.velocity_rad_s[i] = 0.5;
    s.right.position_rad[i] = -0.125 * static_cast<double>(i);
    s.right.velocity_rad_s[i] = -1.0;
  }
  s.head_pan_rad = 0.75;
  const auto names = valved::baxter_joint_names();
  valved::RosJointStateSample sample(names);
  sample.fill(s);

  Cdr cdr;
  cdr.put<std::int32_t>(1700000001);
  cdr.put<std::uint32_t>(250000000);
  cdr.str("");
  cdr.put<std::uint32_t>(15);
  for (const auto& n : names) cdr.str(n);
  cdr.put<std::uint32_t>(15);
  for (std::size_t i = 0; i < 7; ++i) cdr.put<double>(s.left.position_rad[i]);
  for (std::size_t i = 0; i < 7; ++i) cdr.put<double>(s.right.position_rad[i]);
  cdr.put<double>(0.75);
  cdr.put<std::uint32_t>(15);
  for (int i = 0; i < 7; ++i) cdr.put<double>(0.5);
  for (int i = 0; i < 7; ++i) cdr.put<double>(-1.0);
  cdr.put<double>(0.0);
  cdr.put<std::uint32_t>(0);  // effort: empty

  std::string type_name;
  const auto got = roundtrip_serialized(sensor_msgs_msg_dds__JointState__desc, valved::kRosJointStatesTopic,
                                        sample.msg(), &type_name);
  EXPECT_EQ(type_name, "sensor_msgs::msg::dds_::JointState_");
  EXPECT_STREQ(valved::kRosJointStatesTopic, "rt/valved/joint_states");
  ASSERT_FALSE(got.empty()) << "no sample received on loopback";
  ASSERT_GE(got.size(), 4u);
  EXPECT_EQ(got[0], 0x00);
  EXPECT_EQ(got[1], 0x01) << "not XCDR1 little-endian";
  // Compare the payload; the options' padding count is checked only when Cyclone sets it.
  const auto want = cdr.bytes();
  ASSERT_GE(got.size(), want.size() - want[3]);
  const std::vector<std::uint8_t> got_payload(got.begin() + 4,
                                              got.begin() + static_cast<long>(want.size() - want[3]));
  const std::vector<std::uint8_t> want_payload(want.begin() + 4, want.end() - want[3]);
  EXPECT_EQ(got_payload, want_payload);
}

TEST(RosFacing, ValvePoseBytesMatchTheRos2Layout) {
  StatusSnapshot s;
  s.stamp_ns = 42'000000007;
  s.filtered.valid = true;
  s.filtered.p_base = {0.8, -0.2, 0.3};
  s.filtered.q_base = Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5);
  valved::RosValvePoseSample sample("base");
  sample.fill(s);
  Cdr cdr;
  cdr.put<std::int32_t>(42);
  cdr.put<std::uint32_t>(7);
  cdr.str("base");
  for (double v : {0.8, -0.2, 0.3, 0.5, 0.5, 0.5, 0.5}) cdr.put<double>(v);
  std::string type_name;
  const auto got = roundtrip_serialized(geometry_msgs_msg_dds__PoseStamped__desc, valved::kRosValvePoseTopic,
                                        sample.msg(), &type_name);
  EXPECT_EQ(type_name, "geometry_msgs::msg::dds_::PoseStamped_");
  const auto want = cdr.bytes();
  ASSERT_GE(got.size(), want.size() - want[3]);
  EXPECT_EQ(std::vector<std::uint8_t>(got.begin(), got.begin() + 2), std::vector<std::uint8_t>({0x00, 0x01}));
  EXPECT_EQ(
      std::vector<std::uint8_t>(got.begin() + 4, got.begin() + static_cast<long>(want.size() - want[3])),
      std::vector<std::uint8_t>(want.begin() + 4, want.end() - want[3]));
}

}  // namespace
