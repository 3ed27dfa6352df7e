#pragma once
/// Conversions between valved's plain structs (StatusSnapshot, Event, Command) and the
/// idlc-generated DDS samples, and the ROS 2-facing JointState / PoseStamped. The *Sample
/// holders own the buffers their sequences point into, so filling one does not allocate.
/// Used on the DDS thread and in tools; none of this runs on the control thread.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "daemon/dds/operator_command.hpp"
#include "daemon/dds/status_event.hpp"
#include "daemon/dds/status_snapshot.hpp"
#include "ros2.h"
#include "valved.h"

namespace valved {

/// A status sample and the storage of its pending queue and fault names. Not copyable.
struct DdsStatusSample {
  valved_msg_Status msg{};
  std::array<valved_msg_ValveTarget, kMaxValveTargets> pending{};
  std::array<valved_msg_Name, kMaxFaults> faults{};
  DdsStatusSample();
  DdsStatusSample(const DdsStatusSample&) = delete;
  DdsStatusSample& operator=(const DdsStatusSample&) = delete;
};

/// A command sample and the storage of its targets. Not copyable.
struct DdsCommandSample {
  valved_msg_Command msg{};
  std::array<valved_msg_ValveTarget, kMaxValveTargets> targets{};
  DdsCommandSample();
  DdsCommandSample(const DdsCommandSample&) = delete;
  DdsCommandSample& operator=(const DdsCommandSample&) = delete;
};

/// Fills out.msg from a snapshot (serial and counters are left to the caller).
void to_dds(const StatusSnapshot& s, std::string_view robot_id, DdsStatusSample& out) noexcept;
/// The snapshot a status sample carries (sequence lengths clamped to their bounds).
void from_dds(const valved_msg_Status& m, StatusSnapshot& out) noexcept;

void to_dds(const Command& c, std::string_view robot_id, DdsCommandSample& out) noexcept;
/// False (and out unspecified) when the sample is malformed: an enum or length out of range.
bool from_dds(const valved_msg_Command& m, Command& out) noexcept;

void to_dds(const Event& e, std::string_view robot_id, std::uint64_t serial, valved_msg_Event& out) noexcept;
void from_dds(const valved_msg_Event& m, Event& out) noexcept;

constexpr std::size_t kRosJointCount = 15;  ///< left 7, right 7, head_pan

/// Baxter's joint names in the order of the ROS JointState: left_s0..left_w2, right_..., head_pan.
std::array<std::string, kRosJointCount> baxter_joint_names();

/// sensor_msgs/JointState with owned name/position/velocity buffers. Not copyable.
class RosJointStateSample {
 public:
  explicit RosJointStateSample(const std::array<std::string, kRosJointCount>& names);
  RosJointStateSample(const RosJointStateSample&) = delete;
  RosJointStateSample& operator=(const RosJointStateSample&) = delete;
  /// Positions and velocities of both arms and the head (effort left empty); frame_id "".
  void fill(const StatusSnapshot& s) noexcept;
  const sensor_msgs_msg_dds__JointState_& msg() const noexcept { return msg_; }

 private:
  std::array<std::string, kRosJointCount> names_;
  std::array<char*, kRosJointCount> name_ptrs_{};
  std::array<double, kRosJointCount> position_{};
  std::array<double, kRosJointCount> velocity_{};
  char frame_id_[1] = {'\0'};
  sensor_msgs_msg_dds__JointState_ msg_{};
};

/// geometry_msgs/PoseStamped of the filtered valve estimate in frame_id. Not copyable.
class RosValvePoseSample {
 public:
  explicit RosValvePoseSample(std::string frame_id);
  RosValvePoseSample(const RosValvePoseSample&) = delete;
  RosValvePoseSample& operator=(const RosValvePoseSample&) = delete;
  void fill(const StatusSnapshot& s) noexcept;
  const geometry_msgs_msg_dds__PoseStamped_& msg() const noexcept { return msg_; }

 private:
  std::string frame_id_;
  geometry_msgs_msg_dds__PoseStamped_ msg_{};
};

/// ROS builtin_interfaces/Time from nanoseconds since the epoch.
builtin_interfaces_msg_dds__Time_ ros_time(std::int64_t stamp_ns) noexcept;

}  // namespace valved
