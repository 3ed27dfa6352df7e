#include "daemon/backends/dds/joint_state_check.hpp"

#include <cmath>
#include <cstring>

namespace valved {

namespace {

// A reading may run ahead of the velocity limit by this factor and slack (encoder noise, stamp
// jitter); beyond it the joint cannot have got there, so the reading is wrong.
constexpr double kJumpFactor = 1.5;
constexpr double kJumpSlackRad = 0.02;

constexpr const char* kArmJointSuffix[kinematics::kArmJoints] = {"s0", "s1", "e0", "e1", "w0", "w1", "w2"};

}  // namespace

const char* to_string(JointStateVerdict v) noexcept {
  switch (v) {
    case JointStateVerdict::kAccepted:
      return "accepted";
    case JointStateVerdict::kForeign:
      return "foreign";
    case JointStateVerdict::kOutOfOrder:
      return "out_of_order";
    case JointStateVerdict::kMissing:
      return "missing_joint";
    case JointStateVerdict::kNotFinite:
      return "not_finite";
    case JointStateVerdict::kFuture:
      return "future_stamp";
    case JointStateVerdict::kJump:
      return "jump";
    case JointStateVerdict::kCount:
      break;
  }
  return "unknown";
}

JointStateCheck::JointStateCheck(const kinematics::RobotDescription& robot) {
  for (int s = 0; s < 2; ++s) {
    for (int j = 0; j < kinematics::kArmJoints; ++j)
      vmax_[static_cast<std::size_t>(7 * s + j)] =
          robot.arms[static_cast<std::size_t>(s)].joints[static_cast<std::size_t>(j)].velocity;
  }
  vmax_[14] = robot.head.pan.velocity;
}

int JointStateCheck::slot_of(const char* name) noexcept {
  if (name == nullptr) return -1;
  if (std::strcmp(name, "head_pan") == 0) return 14;
  int base = -1;
  const char* rest = nullptr;
  if (std::strncmp(name, "left_", 5) == 0) {
    base = 0;
    rest = name + 5;
  } else if (std::strncmp(name, "right_", 6) == 0) {
    base = 7;
    rest = name + 6;
  } else {
    return -1;
  }
  for (int j = 0; j < kinematics::kArmJoints; ++j) {
    if (std::strcmp(rest, kArmJointSuffix[j]) == 0) return base + j;
  }
  return -1;
}

JointStateVerdict JointStateCheck::check(const sensor_msgs_msg_dds__JointState_& msg, double stamp_t,
                                         double now_t, RobotSample& out) noexcept {
  std::array<double, kJoints> q{};
  std::array<double, kJoints> v{};
  std::uint32_t seen = 0;  // one bit per slot
  const std::uint32_t n_names = msg.name._length;
  const bool lengths_ok =
      msg.position._length == n_names && (msg.velocity._length == 0 || msg.velocity._length == n_names);
  for (std::uint32_t i = 0; i < n_names; ++i) {
    const int slot = slot_of(msg.name._buffer[i]);
    if (slot < 0) continue;
    seen |= 1u << slot;
    if (!lengths_ok) continue;
    q[static_cast<std::size_t>(slot)] = msg.position._buffer[i];
    v[static_cast<std::size_t>(slot)] = msg.velocity._length == n_names ? msg.velocity._buffer[i] : 0.0;
  }
  if (seen == 0) return JointStateVerdict::kForeign;
  if (have_last_ && std::isfinite(stamp_t) && stamp_t <= last_t_) return JointStateVerdict::kOutOfOrder;

  JointStateVerdict verdict = JointStateVerdict::kAccepted;
  if (seen != (1u << kJoints) - 1 || !lengths_ok) {
    verdict = JointStateVerdict::kMissing;
  } else if (!std::isfinite(stamp_t)) {
    verdict = JointStateVerdict::kNotFinite;
  } else {
    for (int k = 0; k < kJoints && verdict == JointStateVerdict::kAccepted; ++k) {
      if (!std::isfinite(q[static_cast<std::size_t>(k)]) || !std::isfinite(v[static_cast<std::size_t>(k)]))
        verdict = JointStateVerdict::kNotFinite;
    }
  }
  if (verdict == JointStateVerdict::kAccepted && stamp_t > now_t + kMaxFutureS)
    verdict = JointStateVerdict::kFuture;
  if (verdict == JointStateVerdict::kAccepted && have_last_) {
    const double dt = stamp_t - last_t_;
    for (std::size_t k = 0; k < q.size(); ++k) {
      if (std::abs(q[k] - last_q_[k]) > vmax_[k] * dt * kJumpFactor + kJumpSlackRad) {
        verdict = JointStateVerdict::kJump;
        break;
      }
    }
  }

  out.valid = true;
  out.rejected = verdict != JointStateVerdict::kAccepted;
  out.stamp_t = stamp_t;
  for (int s = 0; s < 2; ++s) {
    for (int j = 0; j < kinematics::kArmJoints; ++j) {
      out.q[static_cast<std::size_t>(s)][j] = q[static_cast<std::size_t>(7 * s + j)];
      out.qdot[static_cast<std::size_t>(s)][j] = v[static_cast<std::size_t>(7 * s + j)];
    }
  }
  out.head_pan = q[14];
  if (verdict == JointStateVerdict::kAccepted) {
    last_q_ = q;
    last_t_ = stamp_t;
    have_last_ = true;
  }
  return verdict;
}

}  // namespace valved
