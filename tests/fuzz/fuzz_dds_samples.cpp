// The DDS sample conversions on samples as Cyclone's deserializer can hand them over: char arrays
// of any bytes (no NUL promised), strings of any length, numbers of any bits (NaN, inf),
// sequences of any length their buffers hold. Enums and booleans stay in their declared range,
// as the deserializer checks them. The first byte picks the sample:
//   0 valved Command -> Command -> validate_command, command_to_text
//   1 valved Status -> StatusSnapshot -> status_to_json, status_to_text, back to a sample
//   2 valved Event -> Event -> event_to_line
//   3 sensor_msgs Image_ -> check_image, image_to_bgr, describe_reject; stamps
//   4 sensor_msgs JointState_ -> JointStateCheck (two readings: the jump check)
//   5 a camera request's name -> camera_from_name
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "daemon/backends/camera/camera_request.hpp"
#include "daemon/backends/camera/image_message.hpp"
#include "daemon/backends/dds/joint_state_check.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/dds/dds_command_rules.hpp"
#include "daemon/dds/dds_messages.hpp"
#include "daemon/dds/dds_status_format.hpp"
#include "fuzz_input.hpp"

namespace {

using fuzz::FuzzInput;

template <class Enum>
Enum enum_below(FuzzInput& in, int count) {
  return static_cast<Enum>(in.below(static_cast<std::uint32_t>(count)));
}

void fill_target(FuzzInput& in, valved_msg_ValveTarget& t) {
  in.bytes(t.valve, sizeof t.valve);
  t.direction = enum_below<valved_msg_Direction>(in, 2);
  t.angle_rad = in.take<double>();
}

const valved::StatusSnapshot* fuzzed_latest(FuzzInput& in, valved::StatusSnapshot& s) {
  if (in.byte() % 4 == 0) return nullptr;
  s.state.assign(in.text(40));
  s.simulator = in.byte() & 1;
  return &s;
}

void command(FuzzInput& in) {
  valved_msg_Command m{};
  in.bytes(m.robot_id, sizeof m.robot_id);
  m.command_id = in.take<std::uint64_t>();
  m.kind = enum_below<valved_msg_CommandKind>(in, 7);
  std::vector<valved_msg_ValveTarget> targets(in.below(20));
  for (auto& t : targets) fill_target(in, t);
  m.targets._buffer = targets.data();
  m.targets._length = m.targets._maximum = static_cast<std::uint32_t>(targets.size());
  in.bytes(m.valve, sizeof m.valve);

  valved::Command c;
  if (!valved::from_dds(m, c)) return;
  FUZZ_CHECK(c.target_count <= valved::kMaxValveTargets);
  FUZZ_CHECK(c.valve.view().size() <= valved::ValveString::kCapacity);
  valved::CommandRules rules;
  rules.valves = {"left/a", "right/b"};
  valved::StatusSnapshot latest;
  const auto reason = valved::validate_command(c, rules, fuzzed_latest(in, latest));
  if (reason) FUZZ_CHECK(!reason->empty());
  FUZZ_CHECK(!valved::command_to_text(c).empty());
}

void estimate(FuzzInput& in, valved_msg_ValveEstimate& e) {
  in.bytes(&e, sizeof e);
  e.valid = in.byte() & 1;
}

void status(FuzzInput& in) {
  valved_msg_Status m{};
  in.bytes(m.robot_id, sizeof m.robot_id);
  m.serial = in.take<std::uint64_t>();
  m.stamp_ns = in.take<std::int64_t>();
  m.simulator = in.byte() & 1;
  in.bytes(m.state, sizeof m.state);
  in.bytes(m.state_phase, sizeof m.state_phase);
  in.bytes(m.previous_state, sizeof m.previous_state);
  in.bytes(m.reason, sizeof m.reason);
  m.state_elapsed_s = in.take<double>();
  m.has_target = in.byte() & 1;
  fill_target(in, m.target);
  std::vector<valved_msg_ValveTarget> pending(in.below(20));
  for (auto& t : pending) fill_target(in, t);
  m.pending._buffer = pending.data();
  m.pending._length = m.pending._maximum = static_cast<std::uint32_t>(pending.size());
  m.active_arm = enum_below<valved_msg_Arm>(in, 3);
  m.head_pan_rad = in.take<double>();
  in.bytes(&m.left, sizeof m.left);
  in.bytes(&m.right, sizeof m.right);
  estimate(in, m.latest);
  estimate(in, m.filtered);
  m.e_p_m = in.take<double>();
  m.e_o_rad = in.take<double>();
  in.bytes(&m.timing, sizeof m.timing);
  in.bytes(m.vision, sizeof m.vision);
  m.rt.ok = in.byte() & 1;
  m.rt.enforced = in.byte() & 1;
  m.rt.memory_locked = in.byte() & 1;
  m.rt.priority = in.take<std::int32_t>();
  m.rt.cpu = in.take<std::int32_t>();
  in.bytes(m.rt.message, sizeof m.rt.message);
  std::vector<valved_msg_Name> faults(in.below(24));
  for (auto& f : faults) in.bytes(f, sizeof f);
  m.faults._buffer = faults.data();
  m.faults._length = m.faults._maximum = static_cast<std::uint32_t>(faults.size());
  m.commands_accepted = in.take<std::uint64_t>();
  m.commands_rejected = in.take<std::uint64_t>();

  valved::RobotStatus st;
  st.robot_id = std::string(m.robot_id, ::strnlen(m.robot_id, sizeof m.robot_id));
  valved::from_dds(m, st.snapshot);
  FUZZ_CHECK(st.snapshot.pending_count <= valved::kMaxValveTargets);
  FUZZ_CHECK(st.snapshot.fault_count <= valved::kMaxFaults);
  FUZZ_CHECK(!valved::status_to_json(st).empty());
  FUZZ_CHECK(!valved::status_to_text(st).empty());
  valved::DdsStatusSample back;
  valved::to_dds(st.snapshot, st.robot_id, back);
  FUZZ_CHECK(back.msg.pending._length == st.snapshot.pending_count);
}

void event(FuzzInput& in) {
  valved_msg_Event m{};
  in.bytes(m.robot_id, sizeof m.robot_id);
  m.serial = in.take<std::uint64_t>();
  m.stamp_ns = in.take<std::int64_t>();
  m.kind = enum_below<valved_msg_EventKind>(in, 4);
  in.bytes(m.from_state, sizeof m.from_state);
  in.bytes(m.to_state, sizeof m.to_state);
  in.bytes(m.reason, sizeof m.reason);
  in.bytes(m.valve, sizeof m.valve);
  m.outcome = enum_below<valved_msg_Outcome>(in, 4);
  m.command_id = in.take<std::uint64_t>();
  m.e_p_m = in.take<double>();
  m.e_o_rad = in.take<double>();
  valved::RobotEvent e;
  valved::from_dds(m, e.event);
  valved::RobotStatus latest;
  FUZZ_CHECK(!valved::event_to_line(e, (in.byte() & 1) ? &latest : nullptr).empty());
}

void image(FuzzInput& in) {
  valved::ImageMsg m{};
  m.header.stamp.sec = in.take<std::int32_t>();
  m.header.stamp.nanosec = in.take<std::uint32_t>();
  std::string frame_id = in.text(64);
  m.header.frame_id = frame_id.data();
  const std::uint8_t shape = in.byte();
  // Mostly small frames, so the data can fill them; any 32-bit size now and then.
  m.width = (shape & 0x80) ? in.take<std::uint32_t>() : 1 + in.below(64);
  m.height = (shape & 0x40) ? in.take<std::uint32_t>() : 1 + in.below(64);
  static const char* const kEncodings[] = {"bgr8", "rgb8", "mono8", "bgra8", "16UC1", ""};
  std::string encoding = (shape & 0x20) ? in.text(16) : kEncodings[in.below(6)];
  m.encoding = encoding.data();
  m.is_bigendian = in.byte() & 1;
  const std::uint32_t channels = encoding == "mono8" ? 1 : 3;
  m.step = (shape & 0x10) ? in.take<std::uint32_t>() : m.width * channels + in.below(4);
  // The camera's size: the frame's, or another.
  int width = static_cast<int>(m.width), height = static_cast<int>(m.height);
  if (shape & 0x08) {
    width = static_cast<int>(in.take<std::int32_t>());
    height = static_cast<int>(in.take<std::int32_t>());
  }
  std::string pixels = in.rest();
  m.data._buffer = reinterpret_cast<std::uint8_t*>(pixels.data());
  m.data._length = m.data._maximum = static_cast<std::uint32_t>(pixels.size());

  const valved::ImageReject verdict = valved::check_image(m, width, height);
  cv::Mat bgr;
  FUZZ_CHECK(valved::image_to_bgr(m, width, height, bgr) == verdict);
  if (verdict == valved::ImageReject::kNone) {
    FUZZ_CHECK(bgr.type() == CV_8UC3 && bgr.cols == width && bgr.rows == height);
  } else {
    FUZZ_CHECK(bgr.empty());
    FUZZ_CHECK(!valved::describe_reject(m, verdict, width, height).empty());
  }
  std::int64_t mono = 0;
  (void)valved::stamp_to_monotonic(m.header.stamp.sec, m.header.stamp.nanosec,
                                   static_cast<std::int64_t>(m.width) << 20, m.height, mono);
  (void)valved::monotonic_to_stamp(mono, m.step, m.width);
}

void joint_state(FuzzInput& in) {
  static const kinematics::RobotDescription robot =
      valved::load_robot_description(std::string(VALVED_SOURCE_DIR) + "/etc/robot/baxter.yaml");
  static const auto ours = valved::baxter_joint_names();
  valved::JointStateCheck check(robot);
  for (int reading = 0; reading < 2; ++reading) {
    sensor_msgs_msg_dds__JointState_ m{};
    std::vector<std::string> names(in.below(24));
    for (auto& n : names) {
      const std::uint8_t b = in.byte();
      n = b < 0xc0 ? ours[b % ours.size()] : in.text(32);
    }
    std::vector<char*> name_ptrs;
    for (auto& n : names) name_ptrs.push_back(n.data());
    m.name._buffer = name_ptrs.data();
    m.name._length = m.name._maximum = static_cast<std::uint32_t>(name_ptrs.size());
    std::vector<double> position(in.below(24)), velocity(in.below(24));
    for (auto& p : position) p = (in.byte() & 1) ? in.take<double>() : 0.01 * in.take<std::int8_t>();
    for (auto& v : velocity) v = in.take<double>();
    m.position._buffer = position.data();
    m.position._length = m.position._maximum = static_cast<std::uint32_t>(position.size());
    m.velocity._buffer = velocity.data();
    m.velocity._length = m.velocity._maximum = static_cast<std::uint32_t>(velocity.size());
    const double stamp_t = in.take<double>(), now_t = in.take<double>();
    valved::RobotSample out;
    const valved::JointStateVerdict v = check.check(m, stamp_t, now_t, out);
    FUZZ_CHECK(v < valved::JointStateVerdict::kCount);
    FUZZ_CHECK(valved::to_string(v) != nullptr);
    if (v == valved::JointStateVerdict::kAccepted) {
      FUZZ_CHECK(out.valid && !out.rejected);
      FUZZ_CHECK(out.q[0].allFinite() && out.q[1].allFinite() && std::isfinite(out.head_pan));
    }
  }
}

void camera_name(FuzzInput& in) {
  // A DDS string ends at its NUL: compare what camera_from_name() sees.
  const std::string bytes = in.rest();
  const std::string name = bytes.c_str();
  if (const auto id = valved::camera_from_name(bytes.c_str())) {
    FUZZ_CHECK(std::string(valved::baxter_camera_name(*id)) == name);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzInput in(data, size);
  switch (in.byte() % 6) {
    case 0:
      command(in);
      break;
    case 1:
      status(in);
      break;
    case 2:
      event(in);
      break;
    case 3:
      image(in);
      break;
    case 4:
      joint_state(in);
      break;
    default:
      camera_name(in);
      break;
  }
  return 0;
}
