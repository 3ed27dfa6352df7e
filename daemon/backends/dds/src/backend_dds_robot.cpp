#include "daemon/backends/dds/backend_dds_robot.hpp"

#include <algorithm>
#include <cmath>

#include "baxter_core_msgs.h"
#include "daemon/dds/dds_messages.hpp"
#include "daemon/dds/dds_participant.hpp"
#include "daemon/dds/dds_topic.hpp"
#include "ros2.h"
#include "rt/rt_setup.hpp"

namespace valved {

namespace {

constexpr std::int32_t kVelocityMode = 2;  // baxter_core_msgs/JointCommand VELOCITY_MODE
// The head is sent a target this many control periods ahead at the commanded speed, so it
// moves at that speed until the next command (Baxter's head takes targets, not velocities).
constexpr double kHeadLeadPeriods = 3.0;
constexpr double kMinSpeedRatio = 0.01;
// A command the control thread stopped renewing is zeroed after this many periods (Baxter
// itself would hold only after 0.2 s).
constexpr double kCommandLapsePeriods = 5.0;

/// One limb's JointCommand_ with its names and values in buffers of its own.
class LimbCommand {
 public:
  explicit LimbCommand(int side) {
    const auto all = baxter_joint_names();
    for (int j = 0; j < kinematics::kArmJoints; ++j) {
      names_[static_cast<std::size_t>(j)] = all[static_cast<std::size_t>(7 * side + j)];
      ptrs_[static_cast<std::size_t>(j)] = names_[static_cast<std::size_t>(j)].data();
    }
    msg_.mode = kVelocityMode;
    msg_.command._maximum = msg_.command._length = kinematics::kArmJoints;
    msg_.command._buffer = values_.data();
    msg_.command._release = false;
    msg_.names._maximum = msg_.names._length = kinematics::kArmJoints;
    msg_.names._buffer = ptrs_.data();
    msg_.names._release = false;
  }
  LimbCommand(const LimbCommand&) = delete;
  LimbCommand& operator=(const LimbCommand&) = delete;
  const baxter_core_msgs_msg_dds__JointCommand_& fill(const kinematics::JointVector& qdot) noexcept {
    for (int j = 0; j < kinematics::kArmJoints; ++j) values_[static_cast<std::size_t>(j)] = qdot[j];
    return msg_;
  }

 private:
  std::array<std::string, kinematics::kArmJoints> names_;
  std::array<char*, kinematics::kArmJoints> ptrs_{};
  std::array<double, kinematics::kArmJoints> values_{};
  baxter_core_msgs_msg_dds__JointCommand_ msg_{};
};

RobotCondition condition_of(const baxter_core_msgs_msg_dds__AssemblyState_& s) noexcept {
  if (s.stopped || s.estop_button == 1) return RobotCondition::kEstop;  // ESTOP_BUTTON_PRESSED
  if (s.error) return RobotCondition::kError;
  if (!s.enabled) return RobotCondition::kDisabled;
  return RobotCondition::kReady;
}

}  // namespace

struct DdsRobotBackend::Dds {
  Dds(const Config& c)
      : participant(c.dds),
        joint_states_topic(participant, sensor_msgs_msg_dds__JointState__desc,
                           c.backend.topics.joint_states.c_str(), DdsTopicKind::kRos),
        left_topic(participant, baxter_core_msgs_msg_dds__JointCommand__desc,
                   c.backend.topics.left_command.c_str(), DdsTopicKind::kRos),
        right_topic(participant, baxter_core_msgs_msg_dds__JointCommand__desc,
                    c.backend.topics.right_command.c_str(), DdsTopicKind::kRos),
        head_command_topic(participant, baxter_core_msgs_msg_dds__HeadPanCommand__desc,
                           c.backend.topics.head_command.c_str(), DdsTopicKind::kRos),
        head_state_topic(participant, baxter_core_msgs_msg_dds__HeadState__desc,
                         c.backend.topics.head_state.c_str(), DdsTopicKind::kRos),
        robot_state_topic(participant, baxter_core_msgs_msg_dds__AssemblyState__desc,
                          c.backend.topics.robot_state.c_str(), DdsTopicKind::kRos),
        joint_states(joint_states_topic),
        left(left_topic),
        right(right_topic),
        head_command(head_command_topic),
        head_state(head_state_topic),
        robot_state(robot_state_topic) {}

  DdsParticipant participant;
  DdsTopic joint_states_topic, left_topic, right_topic, head_command_topic, head_state_topic,
      robot_state_topic;
  DdsReader<sensor_msgs_msg_dds__JointState_> joint_states;
  DdsWriter<baxter_core_msgs_msg_dds__JointCommand_> left, right;
  DdsWriter<baxter_core_msgs_msg_dds__HeadPanCommand_> head_command;
  DdsReader<baxter_core_msgs_msg_dds__HeadState_> head_state;
  DdsReader<baxter_core_msgs_msg_dds__AssemblyState_> robot_state;
  LimbCommand left_command{0}, right_command{1};
};

DdsRobotBackend::DdsRobotBackend(const Config& config, const kinematics::RobotDescription& robot,
                                 const DaemonClock& clock)
    : clock_(clock),
      period_s_(config.control.period_s),
      head_vmax_(robot.head.pan.velocity),
      rt_priority_(std::max(1, config.rt.priority - 10)),
      dds_(std::make_unique<Dds>(config)),
      check_(robot) {
  newest_.condition = RobotCondition::kDisabled;
}

DdsRobotBackend::~DdsRobotBackend() {
  stop();
}

void DdsRobotBackend::start() {
  if (thread_.joinable()) return;
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
}

void DdsRobotBackend::stop() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  if (!dds_) return;
  // The last word to both limbs is zero velocity, whatever the control thread sent last.
  (void)dds_->left.write(dds_->left_command.fill(kinematics::JointVector::Zero()));
  (void)dds_->right.write(dds_->right_command.fill(kinematics::JointVector::Zero()));
  commands_written_.fetch_add(1, std::memory_order_relaxed);
}

bool DdsRobotBackend::read(RobotSample& out) noexcept {
  std::uint64_t seq = 0;
  const rt::NothrowCopy<RobotSample>& b = readings_.peek(&seq);
  if (seq == 0) return false;
  out = b.value;
  return true;
}

void DdsRobotBackend::command(const RobotCommandSample& command) noexcept {
  commands_.write(command);
}

DdsRobotStats DdsRobotBackend::stats() const noexcept {
  DdsRobotStats s;
  s.joint_states = joint_states_.load(std::memory_order_relaxed);
  for (std::size_t i = 0; i < s.verdicts.size(); ++i)
    s.verdicts[i] = verdicts_[i].load(std::memory_order_relaxed);
  s.commands_written = commands_written_.load(std::memory_order_relaxed);
  s.zero_for_stale = zero_for_stale_.load(std::memory_order_relaxed);
  s.zero_for_robot = zero_for_robot_.load(std::memory_order_relaxed);
  s.head_commands = head_commands_.load(std::memory_order_relaxed);
  s.robot_states = robot_states_.load(std::memory_order_relaxed);
  s.condition = static_cast<RobotCondition>(condition_.load(std::memory_order_relaxed));
  s.head_pan_enabled = head_pan_enabled_.load(std::memory_order_relaxed);
  return s;
}

void DdsRobotBackend::take_inputs(double now) noexcept {
  Dds& d = *dds_;
  RobotCondition condition = static_cast<RobotCondition>(condition_.load(std::memory_order_relaxed));
  d.robot_state.take([&](const baxter_core_msgs_msg_dds__AssemblyState_& s, const dds_sample_info_t& info) {
    if (!info.valid_data) return;
    condition = condition_of(s);
    robot_states_.fetch_add(1, std::memory_order_relaxed);
  });
  condition_.store(static_cast<std::uint8_t>(condition), std::memory_order_relaxed);
  d.head_state.take([&](const baxter_core_msgs_msg_dds__HeadState_& s, const dds_sample_info_t& info) {
    if (info.valid_data) head_pan_enabled_.store(s.isPanEnabled, std::memory_order_relaxed);
  });

  // JointState stamps are CLOCK_REALTIME (the robot's, kept in sync by NTP/chrony): moved onto
  // the DaemonClock through this instant's realtime - monotonic offset.
  const std::int64_t offset_ns = DaemonClock::realtime_ns() - DaemonClock::monotonic_ns();
  bool fresh = false;
  d.joint_states.take([&](const sensor_msgs_msg_dds__JointState_& m, const dds_sample_info_t& info) {
    if (!info.valid_data) return;
    joint_states_.fetch_add(1, std::memory_order_relaxed);
    const std::int64_t stamp_ns =
        static_cast<std::int64_t>(m.header.stamp.sec) * 1'000'000'000 + m.header.stamp.nanosec;
    const double stamp_t = clock_.at(stamp_ns - offset_ns);
    const JointStateVerdict v = check_.check(m, stamp_t, now, newest_);
    verdicts_[static_cast<std::size_t>(v)].fetch_add(1, std::memory_order_relaxed);
    const bool bad = v != JointStateVerdict::kAccepted && v != JointStateVerdict::kForeign &&
                     v != JointStateVerdict::kOutOfOrder;
    if (bad) rejected_until_ = now + kStalePeriods * period_s_;
    // One bad reading among good ones 10 ms apart could fall between two control ticks: the
    // samples after it stay rejected for kStalePeriods periods, so the core always sees it.
    if (v == JointStateVerdict::kAccepted && now < rejected_until_) newest_.rejected = true;
    fresh = fresh || (v != JointStateVerdict::kForeign && v != JointStateVerdict::kOutOfOrder);
  });
  if (fresh || newest_.condition != condition) {
    newest_.condition = condition;
    if (newest_.valid) readings_.write(rt::NothrowCopy<RobotSample>(newest_));
  }
}

void DdsRobotBackend::write_command(const RobotCommandSample& requested, double now) noexcept {
  Dds& d = *dds_;
  RobotCommandSample c = requested;
  const bool fresh = newest_.valid && !newest_.rejected && now - newest_.stamp_t <= kStalePeriods * period_s_;
  const bool ready = newest_.condition == RobotCondition::kReady;
  if (!fresh || !ready) {
    c = RobotCommandSample{};
    (fresh ? zero_for_robot_ : zero_for_stale_).fetch_add(1, std::memory_order_relaxed);
  }
  (void)d.left.write(d.left_command.fill(c.qdot[0]));
  (void)d.right.write(d.right_command.fill(c.qdot[1]));
  commands_written_.fetch_add(1, std::memory_order_relaxed);

  // The head: a target ahead at the commanded speed while it moves; its own position once.
  const double v = std::isfinite(c.head_velocity) ? c.head_velocity : 0.0;
  if (v != 0.0 || head_moving_) {
    baxter_core_msgs_msg_dds__HeadPanCommand_ h{};
    h.target = newest_.head_pan + v * kHeadLeadPeriods * period_s_;
    h.speed_ratio = std::clamp(std::abs(v) / head_vmax_, kMinSpeedRatio, 1.0);
    h.enable_pan_request = 1;
    (void)d.head_command.write(h);
    head_commands_.fetch_add(1, std::memory_order_relaxed);
    head_moving_ = v != 0.0;
  }
}

void DdsRobotBackend::run() noexcept {
  {
    rt::RtPolicy policy;
    policy.priority = rt_priority_;
    policy.lock_memory = false;  // the control thread's set-up locks the process's memory
    try {
      (void)rt::RtSetup(policy).apply_to_current_thread();  // tried: refused, it runs as a normal thread
    } catch (...) {
    }
  }
  std::uint64_t last_seq = 0;
  double last_command_t = clock_.now();
  bool lapsed = true;  // no command yet: nothing to zero
  while (!stop_.load(std::memory_order_acquire)) {
    // Woken by a joint state, or after 1 ms to look for a new command.
    (void)dds_->joint_states.wait(0.001);
    const double now = clock_.now();
    take_inputs(now);
    std::uint64_t seq = 0;
    const RobotCommandSample& c = commands_.peek(&seq).value;
    if (seq != 0 && seq != last_seq) {
      last_seq = seq;
      const RobotCommandSample copy = c;
      write_command(copy, now);
      last_command_t = now;
      lapsed = false;
    } else if (!lapsed && now - last_command_t > kCommandLapsePeriods * period_s_) {
      write_command(RobotCommandSample{}, now);
      lapsed = true;
    }
  }
}

}  // namespace valved
