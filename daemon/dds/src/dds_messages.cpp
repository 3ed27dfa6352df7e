#include "daemon/dds/dds_messages.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace valved {
namespace {

// A received enum field holds whatever 32 bits the peer wrote. Loading a value outside the
// enum's range as the enum is undefined in C++ (UBSan, dds_messages_test: "load of value 42,
// which is not a valid value for type 'valved_msg_CommandKind'"), so its bits are read as an int.
template <class Enum>
std::int64_t enum_bits(const Enum& e) noexcept {
  std::int32_t v = 0;
  static_assert(sizeof e == sizeof v, "IDL enums are 32 bits");
  std::memcpy(&v, &e, sizeof v);
  return v;
}

template <std::size_t N, std::size_t M>
void copy_chars(char (&dst)[N], const FixedString<M>& src) noexcept {
  static_assert(N == M + 1, "FixedString and IDL bound differ");
  std::memcpy(dst, src.chars, N);
  dst[N - 1] = '\0';
}

template <std::size_t N, std::size_t M>
void copy_chars(FixedString<M>& dst, const char (&src)[N]) noexcept {
  static_assert(N == M + 1, "FixedString and IDL bound differ");
  dst.assign(std::string_view(src, ::strnlen(src, N)));
}

void to_dds(const ValveTarget& t, valved_msg_ValveTarget& m) noexcept {
  copy_chars(m.valve, t.valve);
  m.direction =
      t.direction == kinematics::Direction::kClockwise ? valved_msg_DIRECTION_CW : valved_msg_DIRECTION_CCW;
  m.angle_rad = t.angle_rad;
}

bool from_dds(const valved_msg_ValveTarget& m, ValveTarget& t) noexcept {
  copy_chars(t.valve, m.valve);
  const std::int64_t direction = enum_bits(m.direction);
  if (direction != valved_msg_DIRECTION_CW && direction != valved_msg_DIRECTION_CCW) return false;
  t.direction = direction == valved_msg_DIRECTION_CW ? kinematics::Direction::kClockwise
                                                     : kinematics::Direction::kCounterClockwise;
  t.angle_rad = m.angle_rad;
  return true;
}

void to_dds(const ValveEstimateSnapshot& e, valved_msg_ValveEstimate& m) noexcept {
  m.valid = e.valid;
  m.age_s = e.age_s;
  for (int i = 0; i < 3; ++i) m.position_m[i] = e.p_base[i];
  m.orientation_xyzw[0] = e.q_base.x();
  m.orientation_xyzw[1] = e.q_base.y();
  m.orientation_xyzw[2] = e.q_base.z();
  m.orientation_xyzw[3] = e.q_base.w();
  m.alpha_rad = e.alpha_rad;
  m.beta_rad = e.beta_rad;
  m.phi_rad = e.phi_rad;
}

void from_dds(const valved_msg_ValveEstimate& m, ValveEstimateSnapshot& e) noexcept {
  e.valid = m.valid;
  e.age_s = m.age_s;
  for (int i = 0; i < 3; ++i) e.p_base[i] = m.position_m[i];
  e.q_base = Eigen::Quaterniond(m.orientation_xyzw[3], m.orientation_xyzw[0], m.orientation_xyzw[1],
                                m.orientation_xyzw[2]);
  e.alpha_rad = m.alpha_rad;
  e.beta_rad = m.beta_rad;
  e.phi_rad = m.phi_rad;
}

void to_dds(const ArmJointsSnapshot& a, valved_msg_JointSet& m) noexcept {
  for (int i = 0; i < 7; ++i) {
    m.position_rad[i] = a.position_rad[i];
    m.velocity_rad_s[i] = a.velocity_rad_s[i];
    m.command_rad_s[i] = a.command_rad_s[i];
  }
}

void from_dds(const valved_msg_JointSet& m, ArmJointsSnapshot& a) noexcept {
  for (int i = 0; i < 7; ++i) {
    a.position_rad[i] = m.position_rad[i];
    a.velocity_rad_s[i] = m.velocity_rad_s[i];
    a.command_rad_s[i] = m.command_rad_s[i];
  }
}

}  // namespace

DdsStatusSample::DdsStatusSample() {
  msg.pending._buffer = pending.data();
  msg.pending._maximum = kMaxValveTargets;
  msg.pending._release = false;
  msg.faults._buffer = faults.data();
  msg.faults._maximum = kMaxFaults;
  msg.faults._release = false;
}

DdsCommandSample::DdsCommandSample() {
  msg.targets._buffer = targets.data();
  msg.targets._maximum = kMaxValveTargets;
  msg.targets._release = false;
}

void to_dds(const StatusSnapshot& s, std::string_view robot_id, DdsStatusSample& out) noexcept {
  valved_msg_Status& m = out.msg;
  copy_chars(m.robot_id, NameString(robot_id));
  m.stamp_ns = s.stamp_ns;
  m.simulator = s.simulator;
  copy_chars(m.state, s.state);
  copy_chars(m.state_phase, s.state_phase);
  copy_chars(m.previous_state, s.previous_state);
  copy_chars(m.reason, s.reason);
  m.state_elapsed_s = s.state_elapsed_s;
  m.has_target = s.has_target;
  to_dds(s.target, m.target);
  const std::size_t np = std::min<std::size_t>(s.pending_count, kMaxValveTargets);
  for (std::size_t i = 0; i < np; ++i) to_dds(s.pending[i], out.pending[i]);
  m.pending._length = static_cast<uint32_t>(np);
  m.active_arm = s.active_arm == ActiveArm::kLeft    ? valved_msg_ARM_LEFT
                 : s.active_arm == ActiveArm::kRight ? valved_msg_ARM_RIGHT
                                                     : valved_msg_ARM_NONE;
  m.head_pan_rad = s.head_pan_rad;
  to_dds(s.left, m.left);
  to_dds(s.right, m.right);
  to_dds(s.latest, m.latest);
  to_dds(s.filtered, m.filtered);
  m.e_p_m = s.e_p_m;
  m.e_o_rad = s.e_o_rad;
  m.timing = {s.timing.cycles,         s.timing.overruns,       s.timing.missed_periods,
              s.timing.wake_p50_us,    s.timing.wake_p99_us,    s.timing.wake_max_us,
              s.timing.compute_p50_us, s.timing.compute_p99_us, s.timing.compute_max_us};
  for (std::size_t c = 0; c < s.vision.size(); ++c)
    m.vision[c] = {s.vision[c].results, s.vision[c].p50_ms, s.vision[c].p99_ms, s.vision[c].rejected};
  m.rt.ok = s.rt.ok;
  m.rt.enforced = s.rt.enforced;
  m.rt.memory_locked = s.rt.memory_locked;
  m.rt.priority = s.rt.priority;
  m.rt.cpu = s.rt.cpu;
  copy_chars(m.rt.message, s.rt.message);
  const std::size_t nf = std::min<std::size_t>(s.fault_count, kMaxFaults);
  for (std::size_t i = 0; i < nf; ++i) copy_chars(out.faults[i], s.faults[i]);
  m.faults._length = static_cast<uint32_t>(nf);
}

void from_dds(const valved_msg_Status& m, StatusSnapshot& s) noexcept {
  s.stamp_ns = m.stamp_ns;
  s.simulator = m.simulator;
  copy_chars(s.state, m.state);
  copy_chars(s.state_phase, m.state_phase);
  copy_chars(s.previous_state, m.previous_state);
  copy_chars(s.reason, m.reason);
  s.state_elapsed_s = m.state_elapsed_s;
  s.has_target = m.has_target;
  from_dds(m.target, s.target);
  const std::size_t np = std::min<std::size_t>(m.pending._length, kMaxValveTargets);
  for (std::size_t i = 0; i < np; ++i) from_dds(m.pending._buffer[i], s.pending[i]);
  s.pending_count = static_cast<std::uint8_t>(np);
  const std::int64_t arm = enum_bits(m.active_arm);
  s.active_arm = arm == valved_msg_ARM_LEFT    ? ActiveArm::kLeft
                 : arm == valved_msg_ARM_RIGHT ? ActiveArm::kRight
                                               : ActiveArm::kNone;
  s.head_pan_rad = m.head_pan_rad;
  from_dds(m.left, s.left);
  from_dds(m.right, s.right);
  from_dds(m.latest, s.latest);
  from_dds(m.filtered, s.filtered);
  s.e_p_m = m.e_p_m;
  s.e_o_rad = m.e_o_rad;
  s.timing = {m.timing.cycles,         m.timing.overruns,       m.timing.missed_periods,
              m.timing.wake_p50_us,    m.timing.wake_p99_us,    m.timing.wake_max_us,
              m.timing.compute_p50_us, m.timing.compute_p99_us, m.timing.compute_max_us};
  for (std::size_t c = 0; c < s.vision.size(); ++c)
    s.vision[c] = {m.vision[c].results, m.vision[c].p50_ms, m.vision[c].p99_ms, m.vision[c].rejected};
  s.rt.ok = m.rt.ok;
  s.rt.enforced = m.rt.enforced;
  s.rt.memory_locked = m.rt.memory_locked;
  s.rt.priority = m.rt.priority;
  s.rt.cpu = m.rt.cpu;
  copy_chars(s.rt.message, m.rt.message);
  const std::size_t nf = std::min<std::size_t>(m.faults._length, kMaxFaults);
  for (std::size_t i = 0; i < nf; ++i) copy_chars(s.faults[i], m.faults._buffer[i]);
  s.fault_count = static_cast<std::uint8_t>(nf);
}

void to_dds(const Command& c, std::string_view robot_id, DdsCommandSample& out) noexcept {
  valved_msg_Command& m = out.msg;
  copy_chars(m.robot_id, NameString(robot_id));
  m.command_id = c.id;
  m.kind = static_cast<valved_msg_CommandKind>(static_cast<int>(c.kind));
  const std::size_t n = std::min<std::size_t>(c.target_count, kMaxValveTargets);
  for (std::size_t i = 0; i < n; ++i) to_dds(c.targets[i], out.targets[i]);
  m.targets._length = static_cast<uint32_t>(n);
  copy_chars(m.valve, c.valve);
}

bool from_dds(const valved_msg_Command& m, Command& c) noexcept {
  c.id = m.command_id;
  const std::int64_t kind = enum_bits(m.kind);
  if (kind < 0 || kind > static_cast<int>(CommandKind::kDarken)) return false;
  c.kind = static_cast<CommandKind>(kind);
  if (m.targets._length > kMaxValveTargets) return false;
  c.target_count = static_cast<std::uint8_t>(m.targets._length);
  for (std::size_t i = 0; i < c.target_count; ++i) {
    if (!from_dds(m.targets._buffer[i], c.targets[i])) return false;
  }
  copy_chars(c.valve, m.valve);
  return true;
}

void to_dds(const Event& e, std::string_view robot_id, std::uint64_t serial, valved_msg_Event& m) noexcept {
  copy_chars(m.robot_id, NameString(robot_id));
  m.serial = serial;
  m.stamp_ns = e.stamp_ns;
  m.kind = static_cast<valved_msg_EventKind>(static_cast<int>(e.kind));
  copy_chars(m.from_state, e.from_state);
  copy_chars(m.to_state, e.to_state);
  copy_chars(m.reason, e.reason);
  copy_chars(m.valve, e.valve);
  m.outcome = static_cast<valved_msg_Outcome>(static_cast<int>(e.outcome));
  m.command_id = e.command_id;
  m.e_p_m = e.e_p_m;
  m.e_o_rad = e.e_o_rad;
}

void from_dds(const valved_msg_Event& m, Event& e) noexcept {
  e.stamp_ns = m.stamp_ns;
  const std::int64_t kind = enum_bits(m.kind);
  e.kind = kind >= 0 && kind <= static_cast<int>(EventKind::kFault) ? static_cast<EventKind>(kind)
                                                                    : EventKind::kFault;
  copy_chars(e.from_state, m.from_state);
  copy_chars(e.to_state, m.to_state);
  copy_chars(e.reason, m.reason);
  copy_chars(e.valve, m.valve);
  const std::int64_t outcome = enum_bits(m.outcome);
  e.outcome = outcome >= 0 && outcome <= static_cast<int>(Outcome::kAborted) ? static_cast<Outcome>(outcome)
                                                                             : Outcome::kNone;
  e.command_id = m.command_id;
  e.e_p_m = m.e_p_m;
  e.e_o_rad = m.e_o_rad;
}

std::array<std::string, kRosJointCount> baxter_joint_names() {
  std::array<std::string, kRosJointCount> names;
  const char* joints[7] = {"s0", "s1", "e0", "e1", "w0", "w1", "w2"};
  for (int i = 0; i < 7; ++i) {
    names[static_cast<std::size_t>(i)] = std::string("left_") + joints[i];
    names[static_cast<std::size_t>(i) + 7] = std::string("right_") + joints[i];
  }
  names[14] = "head_pan";
  return names;
}

builtin_interfaces_msg_dds__Time_ ros_time(std::int64_t stamp_ns) noexcept {
  builtin_interfaces_msg_dds__Time_ t{};
  std::int64_t sec = stamp_ns / 1000000000;
  std::int64_t nsec = stamp_ns % 1000000000;
  if (nsec < 0) {
    nsec += 1000000000;
    sec -= 1;
  }
  t.sec = static_cast<int32_t>(sec);
  t.nanosec = static_cast<uint32_t>(nsec);
  return t;
}

RosJointStateSample::RosJointStateSample(const std::array<std::string, kRosJointCount>& names)
    : names_(names) {
  for (std::size_t i = 0; i < kRosJointCount; ++i) name_ptrs_[i] = names_[i].data();
  msg_.header.frame_id = frame_id_;
  msg_.name = {kRosJointCount, kRosJointCount, name_ptrs_.data(), false};
  msg_.position = {kRosJointCount, kRosJointCount, position_.data(), false};
  msg_.velocity = {kRosJointCount, kRosJointCount, velocity_.data(), false};
  msg_.effort = {0, 0, nullptr, false};
}

void RosJointStateSample::fill(const StatusSnapshot& s) noexcept {
  msg_.header.stamp = ros_time(s.stamp_ns);
  for (std::size_t i = 0; i < 7; ++i) {
    position_[i] = s.left.position_rad[i];
    velocity_[i] = s.left.velocity_rad_s[i];
    position_[i + 7] = s.right.position_rad[i];
    velocity_[i + 7] = s.right.velocity_rad_s[i];
  }
  position_[14] = s.head_pan_rad;
  velocity_[14] = 0.0;
}

RosValvePoseSample::RosValvePoseSample(std::string frame_id) : frame_id_(std::move(frame_id)) {
  msg_.header.frame_id = frame_id_.data();
  msg_.pose.orientation.w = 1.0;
}

void RosValvePoseSample::fill(const StatusSnapshot& s) noexcept {
  msg_.header.stamp = ros_time(s.stamp_ns);
  const ValveEstimateSnapshot& e = s.filtered;
  msg_.pose.position = {e.p_base.x(), e.p_base.y(), e.p_base.z()};
  msg_.pose.orientation = {e.q_base.x(), e.q_base.y(), e.q_base.z(), e.q_base.w()};
}

}  // namespace valved
