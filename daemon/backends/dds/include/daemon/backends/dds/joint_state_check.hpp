#pragma once
/// valved::JointStateCheck: turns Baxter's sensor_msgs JointState_ (names in any order, extra
/// names such as the grippers' ignored) into a RobotSample and judges it: a message that names
/// some of our 15 joints but not all, a NaN, a stamp far in the future or a jump beyond a
/// joint's velocity limit since the last accepted reading marks the sample rejected. Runs on the
/// backend's DDS thread; no allocation after construction.

#include <array>
#include <cstdint>

#include "daemon/backends/backend_robot.hpp"
#include "kinematics/robot_description.hpp"
#include "ros2.h"

namespace valved {

/// Why a joint state was not used; counted per reason.
enum class JointStateVerdict : std::uint8_t {
  kAccepted,
  kForeign,     ///< names none of our joints (a gripper-only message): ignored, not an error
  kOutOfOrder,  ///< stamped at or before the last accepted one: ignored
  kMissing,     ///< some of our joints, not all; or names and positions of different lengths
  kNotFinite,   ///< a NaN or infinite position or stamp
  kFuture,      ///< stamped more than kMaxFutureS ahead of now (clocks not in sync)
  kJump,        ///< a joint moved faster than its velocity limit allows since the last reading
  kCount,
};

/// "accepted", "foreign", "out_of_order", "missing_joint", "not_finite", "future_stamp", "jump".
const char* to_string(JointStateVerdict v) noexcept;

class JointStateCheck {
 public:
  /// How far a stamp may lie ahead of the receiver's clock [s].
  static constexpr double kMaxFutureS = 0.05;

  /// Velocity limits from the robot model (the jump check's speeds).
  explicit JointStateCheck(const kinematics::RobotDescription& robot);

  /// Judges msg, received at now_t [s], whose stamp is already on the DaemonClock (stamp_t).
  /// Fills out (q, qdot, head_pan, stamp_t; valid; rejected unless kAccepted) for every verdict
  /// but kForeign and kOutOfOrder, which leave out untouched.
  JointStateVerdict check(const sensor_msgs_msg_dds__JointState_& msg, double stamp_t, double now_t,
                          RobotSample& out) noexcept;

 private:
  // Our joint's slot: 0-6 left, 7-13 right, 14 head_pan.
  static constexpr int kJoints = 15;
  static int slot_of(const char* name) noexcept;

  std::array<double, kJoints> vmax_{};
  std::array<double, kJoints> last_q_{};
  double last_t_ = 0.0;
  bool have_last_ = false;
};

}  // namespace valved
