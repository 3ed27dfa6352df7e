// DdsRobotBackend (backend.kind: dds) against a stand-in Baxter: real Cyclone participants on the
// loopback configuration, the robot's side written here with the same IDL types a ROS 2 bridge
// would carry. Also the IDL's bytes against the ROS 2 layout, and the topics' config keys.
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "alloc_counter.hpp"
#include "baxter_core_msgs.h"
#include "daemon/backends/dds/backend_dds_robot.hpp"
#include "daemon/config/config_error.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/dds/dds_messages.hpp"
#include "daemon/dds/dds_participant.hpp"
#include "daemon/dds/dds_topic.hpp"
#include "ros2.h"

namespace {

using Clock = std::chrono::steady_clock;
using valved::RobotCondition;
using valved::RobotSample;

valved::Config test_config() {
  valved::Config c = valved::load_config(VALVED_SOURCE_DIR "/etc/valved.yaml");
  c.backend.kind = "dds";
  return c;
}

bool eventually(const std::function<bool()>& f, double timeout_s = 10.0) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return f();
}

/// The robot's side of the wire: publishes joint states and its state, records commands.
class StandInBaxter {
 public:
  explicit StandInBaxter(const valved::Config& c)
      : participant_(c.dds),
        js_topic_(participant_, sensor_msgs_msg_dds__JointState__desc, c.backend.topics.joint_states.c_str(),
                  valved::DdsTopicKind::kRos),
        state_topic_(participant_, baxter_core_msgs_msg_dds__AssemblyState__desc,
                     c.backend.topics.robot_state.c_str(), valved::DdsTopicKind::kRos),
        left_topic_(participant_, baxter_core_msgs_msg_dds__JointCommand__desc,
                    c.backend.topics.left_command.c_str(), valved::DdsTopicKind::kRos),
        right_topic_(participant_, baxter_core_msgs_msg_dds__JointCommand__desc,
                     c.backend.topics.right_command.c_str(), valved::DdsTopicKind::kRos),
        head_topic_(participant_, baxter_core_msgs_msg_dds__HeadPanCommand__desc,
                    c.backend.topics.head_command.c_str(), valved::DdsTopicKind::kRos),
        js_(js_topic_),
        state_(state_topic_),
        left_(left_topic_),
        right_(right_topic_),
        head_(head_topic_) {}

  bool matched() const {
    return js_.matched() > 0 && state_.matched() > 0 && left_.matched() > 0 && right_.matched() > 0;
  }

  /// One JointState_: names as given, q by name, stamped stamp_ns (CLOCK_REALTIME).
  void publish(const std::vector<std::string>& names, const std::vector<double>& q, std::int64_t stamp_ns) {
    std::vector<char*> ptrs;
    for (const auto& n : names) ptrs.push_back(const_cast<char*>(n.c_str()));
    std::vector<double> pos = q;
    sensor_msgs_msg_dds__JointState_ m{};
    m.header.stamp.sec = static_cast<std::int32_t>(stamp_ns / 1'000'000'000);
    m.header.stamp.nanosec = static_cast<std::uint32_t>(stamp_ns % 1'000'000'000);
    char empty[1] = {'\0'};
    m.header.frame_id = empty;
    m.name._length = m.name._maximum = static_cast<std::uint32_t>(ptrs.size());
    m.name._buffer = ptrs.data();
    m.position._length = m.position._maximum = static_cast<std::uint32_t>(pos.size());
    m.position._buffer = pos.data();
    ASSERT_EQ(js_.write(m), DDS_RETCODE_OK);
  }
  /// Baxter's 15 joints in its own order (head first, then right, then left) plus a gripper.
  void publish_pose(double left, double right, double head, std::int64_t stamp_ns) {
    std::vector<std::string> names{"head_pan", "l_gripper_l_finger_joint"};
    std::vector<double> q{head, 0.02};
    for (const char* side : {"right_", "left_"}) {
      for (const char* j : {"w2", "w1", "w0", "e1", "e0", "s1", "s0"}) {
        names.push_back(std::string(side) + j);
        q.push_back(side[0] == 'r' ? right : left);
      }
    }
    publish(names, q, stamp_ns);
  }
  void publish_state(bool enabled, bool stopped) {
    baxter_core_msgs_msg_dds__AssemblyState_ s{};
    s.enabled = enabled;
    s.stopped = stopped;
    s.estop_button = stopped ? 1 : 0;
    s.estop_source = stopped ? 1 : 0;
    ASSERT_EQ(state_.write(s), DDS_RETCODE_OK);
  }
  /// The newest command of a limb (names and values) into out; false when none came.
  bool take_left(std::vector<std::string>& names, std::vector<double>& v, int& mode) {
    return take(left_, names, v, mode);
  }
  bool take_right(std::vector<std::string>& names, std::vector<double>& v, int& mode) {
    return take(right_, names, v, mode);
  }
  int take_head(double& target) {
    int n = 0;
    head_.take([&](const baxter_core_msgs_msg_dds__HeadPanCommand_& h, const dds_sample_info_t& info) {
      if (!info.valid_data) return;
      target = h.target;
      ++n;
    });
    return n;
  }

 private:
  static bool take(valved::DdsReader<baxter_core_msgs_msg_dds__JointCommand_>& r,
                   std::vector<std::string>& names, std::vector<double>& v, int& mode) {
    bool got = false;
    r.take([&](const baxter_core_msgs_msg_dds__JointCommand_& c, const dds_sample_info_t& info) {
      if (!info.valid_data) return;
      got = true;
      mode = c.mode;
      names.assign(c.names._buffer, c.names._buffer + c.names._length);
      v.assign(c.command._buffer, c.command._buffer + c.command._length);
    });
    return got;
  }

  valved::DdsParticipant participant_;
  valved::DdsTopic js_topic_, state_topic_, left_topic_, right_topic_, head_topic_;
  valved::DdsWriter<sensor_msgs_msg_dds__JointState_> js_;
  valved::DdsWriter<baxter_core_msgs_msg_dds__AssemblyState_> state_;
  valved::DdsReader<baxter_core_msgs_msg_dds__JointCommand_> left_, right_;
  valved::DdsReader<baxter_core_msgs_msg_dds__HeadPanCommand_> head_;
};

std::int64_t realtime_ns_at(const valved::DaemonClock& clock, double t) {
  return clock.monotonic_at(t) + (valved::DaemonClock::realtime_ns() - valved::DaemonClock::monotonic_ns());
}

class DdsRobotBackendTest : public ::testing::Test {
 protected:
  DdsRobotBackendTest()
      : config_(test_config()),
        robot_(valved::load_robot(config_)),
        baxter_(config_),
        backend_(config_, robot_, clock_) {
    backend_.start();
    EXPECT_TRUE(eventually([&] { return baxter_.matched(); })) << "no match on loopback";
  }
  /// Publishes a pose 2 ms old every 10 ms (100 Hz, as Baxter) while f() is false.
  bool stream_until(double left, const std::function<bool()>& f, double timeout_s = 10.0) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < end) {
      baxter_.publish_pose(left, -left, 0.1, realtime_ns_at(clock_, clock_.now() - 0.002));
      if (f()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

  valved::Config config_;
  kinematics::RobotDescription robot_;
  valved::DaemonClock clock_;
  StandInBaxter baxter_;
  valved::DdsRobotBackend backend_;
};

TEST_F(DdsRobotBackendTest, MapsJointsByNameAndStampsOnTheDaemonClock) {
  RobotSample s;
  const double published_t = clock_.now() - 0.005;
  baxter_.publish_state(true, false);
  ASSERT_TRUE(eventually([&] { return backend_.stats().condition == RobotCondition::kReady; }));
  baxter_.publish_pose(0.3, -0.2, 0.4, realtime_ns_at(clock_, published_t));
  ASSERT_TRUE(eventually([&] { return backend_.read(s) && s.valid; }));
  EXPECT_FALSE(s.rejected);
  EXPECT_EQ(s.condition, RobotCondition::kReady);
  for (int j = 0; j < 7; ++j) {
    EXPECT_DOUBLE_EQ(s.q[0][j], 0.3);
    EXPECT_DOUBLE_EQ(s.q[1][j], -0.2);
  }
  EXPECT_DOUBLE_EQ(s.head_pan, 0.4);
  // The CLOCK_REALTIME stamp lands where it was taken on the CLOCK_MONOTONIC daemon clock.
  EXPECT_NEAR(s.stamp_t, published_t, 1e-3);
  EXPECT_EQ(backend_.stats().verdicts[static_cast<int>(valved::JointStateVerdict::kAccepted)], 1u);
}

TEST_F(DdsRobotBackendTest, CommandsVelocityModePerLimbByNameAndZeroWhenTheReadingGoesStale) {
  baxter_.publish_state(true, false);
  kinematics::JointVector v;
  v << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7;
  valved::RobotCommandSample c;
  c.qdot[0] = v;
  c.qdot[1] = -v;
  std::vector<std::string> names;
  std::vector<double> got;
  int mode = 0;
  ASSERT_TRUE(stream_until(0.0, [&] {
    backend_.command(c);
    return baxter_.take_left(names, got, mode) && !got.empty() && got[0] == 0.1;
  })) << "the left limb never got the command";
  EXPECT_EQ(mode, 2);  // VELOCITY_MODE
  ASSERT_EQ(names.size(), 7u);
  EXPECT_EQ(names[0], "left_s0");
  EXPECT_EQ(names[6], "left_w2");
  for (int j = 0; j < 7; ++j) EXPECT_DOUBLE_EQ(got[static_cast<std::size_t>(j)], v[j]);
  ASSERT_TRUE(
      eventually([&] { return baxter_.take_right(names, got, mode) && !got.empty() && got[6] == -0.7; }));
  EXPECT_EQ(names[0], "right_s0");

  // Joint states stop: after 3 control periods the same request goes out as zero.
  std::this_thread::sleep_for(std::chrono::duration<double>(4 * config_.control.period_s));
  while (baxter_.take_left(names, got, mode)) {
  }
  ASSERT_TRUE(eventually([&] {
    backend_.command(c);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return baxter_.take_left(names, got, mode) && got.size() == 7 && got[0] == 0.0;
  }));
  for (double x : got) EXPECT_EQ(x, 0.0);
  EXPECT_GT(backend_.stats().zero_for_stale, 0u);
}

TEST_F(DdsRobotBackendTest, AnEstoppedRobotIsNamedInTheSampleAndGetsZero) {
  baxter_.publish_state(true, true);
  RobotSample s;
  ASSERT_TRUE(stream_until(0.0, [&] { return backend_.read(s) && s.condition == RobotCondition::kEstop; }));
  EXPECT_STREQ(valved::fault_name(s.condition), "robot_estop");
  valved::RobotCommandSample c;
  c.qdot[0].setConstant(0.2);
  std::vector<std::string> names;
  std::vector<double> got;
  int mode = 0;
  ASSERT_TRUE(stream_until(0.0, [&] {
    backend_.command(c);
    return baxter_.take_left(names, got, mode) && got.size() == 7;
  }));
  for (double x : got) EXPECT_EQ(x, 0.0);
  EXPECT_GT(backend_.stats().zero_for_robot, 0u);
  baxter_.publish_state(false, false);
  EXPECT_TRUE(
      stream_until(0.0, [&] { return backend_.read(s) && s.condition == RobotCondition::kDisabled; }));
}

TEST_F(DdsRobotBackendTest, RejectsNanJumpsMissingJointsAndFutureStampsIgnoresGripperOnlyMessages) {
  using V = valved::JointStateVerdict;
  RobotSample s;
  double t = clock_.now();
  baxter_.publish_pose(0.0, 0.0, 0.0, realtime_ns_at(clock_, t));
  ASSERT_TRUE(eventually([&] { return backend_.read(s) && s.valid && !s.rejected; }));
  auto count = [&](V v) { return backend_.stats().verdicts[static_cast<int>(v)]; };

  // 0.5 rad within milliseconds: far beyond any Baxter joint's speed.
  t = std::max(t + 0.001, clock_.now());  // real stamps: none from the future
  baxter_.publish_pose(0.5, 0.0, 0.0, realtime_ns_at(clock_, t));
  ASSERT_TRUE(eventually([&] { return count(V::kJump) == 1; }));
  ASSERT_TRUE(eventually([&] { return backend_.read(s) && s.rejected; }));

  t = std::max(t + 0.001, clock_.now());  // real stamps: none from the future
  baxter_.publish_pose(std::nan(""), 0.0, 0.0, realtime_ns_at(clock_, t));
  ASSERT_TRUE(eventually([&] { return count(V::kNotFinite) == 1; }));

  t = std::max(t + 0.001, clock_.now());  // real stamps: none from the future
  baxter_.publish({"left_s0", "left_s1"}, {0.0, 0.0}, realtime_ns_at(clock_, t));
  ASSERT_TRUE(eventually([&] { return count(V::kMissing) == 1; }));

  t = std::max(t + 0.001, clock_.now());  // real stamps: none from the future
  baxter_.publish({"l_gripper_l_finger_joint"}, {0.01}, realtime_ns_at(clock_, t));
  ASSERT_TRUE(eventually([&] { return count(V::kForeign) == 1; }));

  // A small, plausible motion is accepted, but the reading stays marked rejected for 3 control
  // periods after a bad one (so a control tick cannot miss it); then it is believed again.
  // (A NaN and, at once, a good one: whenever they are taken, the good one is within the latch.)
  t = std::max(t + 0.001, clock_.now());  // real stamps: none from the future
  baxter_.publish_pose(std::nan(""), 0.0, 0.0, realtime_ns_at(clock_, t));
  t = std::max(t + 0.001, clock_.now());  // real stamps: none from the future
  baxter_.publish_pose(0.001, 0.0, 0.0, realtime_ns_at(clock_, t));
  ASSERT_TRUE(eventually([&] { return backend_.read(s) && s.q[0][0] == 0.001; }));
  EXPECT_TRUE(s.rejected);
  // Both taken (keep-last 1 may drop the NaN when the two arrive together; then only the good).
  ASSERT_TRUE(eventually([&] { return count(V::kAccepted) == 2; })) << [&] {
    std::string v;
    for (int i = 0; i < static_cast<int>(V::kCount); ++i)
      v += std::string(valved::to_string(static_cast<V>(i))) + " " +
           std::to_string(count(static_cast<V>(i))) + "; ";
    return v;
  }();
  // A stamp a second ahead: the robot's clock and this PC's are not in sync.
  baxter_.publish_pose(0.001, 0.0, 0.0, realtime_ns_at(clock_, clock_.now() + 1.0));
  ASSERT_TRUE(eventually([&] { return count(V::kFuture) == 1; }));
  ASSERT_TRUE(eventually([&] {
    t = clock_.now();
    baxter_.publish_pose(0.001, 0.0, 0.0, realtime_ns_at(clock_, t));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return backend_.read(s) && !s.rejected;
  }));
}

TEST_F(DdsRobotBackendTest, StopWritesALastZeroOnBothLimbs) {
  baxter_.publish_state(true, false);
  valved::RobotCommandSample c;
  c.qdot[0].setConstant(0.3);
  c.qdot[1].setConstant(-0.3);
  std::vector<std::string> names;
  std::vector<double> left, right;
  int mode = 0;
  ASSERT_TRUE(stream_until(0.0, [&] {
    backend_.command(c);
    return baxter_.take_left(names, left, mode) && !left.empty() && left[0] == 0.3;
  }));
  backend_.stop();
  std::vector<double> last_left, last_right;
  ASSERT_TRUE(eventually([&] {
    baxter_.take_left(names, last_left, mode);
    baxter_.take_right(names, last_right, mode);
    return last_left.size() == 7 && last_right.size() == 7 && last_left[0] == 0.0 && last_right[0] == 0.0;
  }));
  for (double x : last_left) EXPECT_EQ(x, 0.0);
  for (double x : last_right) EXPECT_EQ(x, 0.0);
}

TEST_F(DdsRobotBackendTest, ReadAndCommandDoNotAllocate) {
  baxter_.publish_state(true, false);
  RobotSample s;
  ASSERT_TRUE(stream_until(0.0, [&] { return backend_.read(s); }));
  valved::RobotCommandSample c;
  c.qdot[0].setConstant(0.01);
  c.head_velocity = 0.1;
  // Like the control thread: many cycles while the backend's thread takes and writes.
  const testing_support::AllocationScope scope;
  for (int i = 0; i < 2000; ++i) {
    (void)backend_.read(s);
    backend_.command(c);
  }
  EXPECT_EQ(scope.count(), 0u);
  double target = 0.0;
  EXPECT_TRUE(stream_until(0.0, [&] { return baxter_.take_head(target) > 0; }));
  EXPECT_GT(target, 0.1);  // ahead of the measured pan, in the commanded direction
}

// ---- the IDL against ROS 2's layout ---------------------------------------------------------

// XCDR1 little-endian, as a ROS 2 node on rmw_cyclonedds serializes.
class Cdr {
 public:
  template <class T>
  void put(T v) {
    while (bytes_.size() % sizeof(T) != 0) bytes_.push_back(0);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  void str(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
  }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

/// The payload (after the 4-byte encapsulation header) of sample as Cyclone puts it on the wire
/// (written and taken back as CDR on loopback), and the topic's type name.
template <class T>
std::vector<std::uint8_t> serialized(const dds_topic_descriptor_t& desc, const T& sample, std::string& type) {
  valved::DdsConfig c;
  c.config = VALVED_SOURCE_DIR "/etc/cyclonedds-loopback.xml";
  valved::DdsParticipant p(c);
  const std::string name = "valved_test/idl_" + std::to_string(::getpid());
  valved::DdsTopic topic(p, desc, name.c_str(), valved::DdsTopicKind::kRos);
  valved::DdsReader<T> reader(topic);
  valved::DdsWriter<T> writer(topic);
  char buf[256] = {};
  dds_get_type_name(topic.get(), buf, sizeof buf);
  type = buf;
  std::vector<std::uint8_t> out;
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (reader.matched() == 0 && Clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(writer.write(sample), DDS_RETCODE_OK);
  while (out.empty() && Clock::now() < deadline) {
    reader.wait(0.1);
    ddsi_serdata* sd = nullptr;
    dds_sample_info_t info;
    if (dds_takecdr(reader.get(), &sd, 1, &info, DDS_ANY_STATE) == 1) {
      out.resize(ddsi_serdata_size(sd));
      ddsi_serdata_to_ser(sd, 0, out.size(), out.data());
      ddsi_serdata_unref(sd);
    }
  }
  if (out.size() < 4) {
    ADD_FAILURE() << "no sample came back on loopback";
    return out;
  }
  EXPECT_EQ(out[1], 0x01) << "not XCDR1 little-endian";
  return std::vector<std::uint8_t>(out.begin() + 4, out.end());
}

std::vector<std::uint8_t> prefix(const std::vector<std::uint8_t>& got, std::size_t n) {
  return std::vector<std::uint8_t>(got.begin(), got.begin() + static_cast<long>(std::min(n, got.size())));
}

TEST(BaxterIdl, JointCommandBytesMatchTheRos2Layout) {
  std::array<double, 2> v{0.5, -0.25};
  std::array<char*, 2> names{const_cast<char*>("left_s0"), const_cast<char*>("left_w2")};
  baxter_core_msgs_msg_dds__JointCommand_ m{};
  m.mode = 2;
  m.command._length = m.command._maximum = 2;
  m.command._buffer = v.data();
  m.names._length = m.names._maximum = 2;
  m.names._buffer = names.data();
  Cdr cdr;
  cdr.put<std::int32_t>(2);
  cdr.put<std::uint32_t>(2);
  cdr.put<double>(0.5);
  cdr.put<double>(-0.25);
  cdr.put<std::uint32_t>(2);
  cdr.str("left_s0");
  cdr.str("left_w2");
  std::string type;
  const auto got = serialized(baxter_core_msgs_msg_dds__JointCommand__desc, m, type);
  EXPECT_EQ(type, "baxter_core_msgs::msg::dds_::JointCommand_");
  EXPECT_EQ(prefix(got, cdr.bytes().size()), cdr.bytes());
}

TEST(BaxterIdl, HeadAndAssemblyStateBytesMatchTheRos2Layout) {
  baxter_core_msgs_msg_dds__HeadPanCommand_ h{0.25, 0.5, 1};
  Cdr ch;
  ch.put<double>(0.25);
  ch.put<double>(0.5);
  ch.put<std::uint8_t>(1);
  std::string type;
  EXPECT_EQ(prefix(serialized(baxter_core_msgs_msg_dds__HeadPanCommand__desc, h, type), ch.bytes().size()),
            ch.bytes());
  EXPECT_EQ(type, "baxter_core_msgs::msg::dds_::HeadPanCommand_");

  baxter_core_msgs_msg_dds__HeadState_ hs{-0.5, true, false, true};
  Cdr chs;
  chs.put<double>(-0.5);
  for (std::uint8_t b : {1, 0, 1}) chs.put<std::uint8_t>(b);
  EXPECT_EQ(prefix(serialized(baxter_core_msgs_msg_dds__HeadState__desc, hs, type), chs.bytes().size()),
            chs.bytes());
  EXPECT_EQ(type, "baxter_core_msgs::msg::dds_::HeadState_");

  baxter_core_msgs_msg_dds__AssemblyState_ a{true, false, true, 3, 4};
  Cdr ca;
  for (std::uint8_t b : {1, 0, 1, 3, 4}) ca.put<std::uint8_t>(b);
  EXPECT_EQ(prefix(serialized(baxter_core_msgs_msg_dds__AssemblyState__desc, a, type), ca.bytes().size()),
            ca.bytes());
  EXPECT_EQ(type, "baxter_core_msgs::msg::dds_::AssemblyState_");
}

// ---- backend.topics ---------------------------------------------------------------------------

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path =
      std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << text;
  return path.string();
}

TEST(RobotTopicsConfig, DefaultsAreBaxtersAndABadNameStopsWithFileLineAndKey) {
  const valved::Config d = valved::load_config(VALVED_SOURCE_DIR "/etc/valved.yaml");
  EXPECT_EQ(d.backend.topics.joint_states, "rt/robot/joint_states");
  EXPECT_EQ(d.backend.topics.left_command, "rt/robot/limb/left/joint_command");
  EXPECT_EQ(d.backend.topics.right_command, "rt/robot/limb/right/joint_command");
  EXPECT_EQ(d.backend.topics.head_command, "rt/robot/head/command_head_pan");
  EXPECT_EQ(d.backend.topics.head_state, "rt/robot/head/head_state");
  EXPECT_EQ(d.backend.topics.robot_state, "rt/robot/state");

  const std::string robot = "robot:\n  model: " VALVED_SOURCE_DIR "/etc/robot/baxter.yaml\n";
  const std::string dds = "dds:\n  config: " VALVED_SOURCE_DIR "/etc/cyclonedds-loopback.xml\n";
  const std::string ok =
      write_temp("topics-ok",
                 robot + dds + "backend:\n  kind: dds\n  topics:\n    joint_states: rt/site/joint_states\n");
  EXPECT_EQ(valved::load_config(ok).backend.topics.joint_states, "rt/site/joint_states");
  const std::string bad =
      write_temp("topics-bad",
                 robot + dds + "backend:\n  kind: dds\n  topics:\n    head_state: /robot/head/head_state\n");
  try {
    (void)valved::load_config(bad);
    ADD_FAILURE() << "a ROS name was accepted";
  } catch (const valved::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(bad + ":8: backend.topics.head_state"), std::string::npos) << what;
    EXPECT_NE(what.find("rt/robot/head/head_state"), std::string::npos) << what;
  }
  const std::string typo =
      write_temp("topics-typo", robot + dds + "backend:\n  topics:\n    joint_state: x\n");
  EXPECT_THROW((void)valved::load_config(typo), valved::ConfigError);
  for (const auto& p : {ok, bad, typo}) std::filesystem::remove(p);
}

}  // namespace
