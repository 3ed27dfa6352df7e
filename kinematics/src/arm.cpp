#include "kinematics/arm.hpp"

#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>

namespace kinematics {

Pose to_pose(const Origin& origin) noexcept {
  Pose t = Pose::Identity();
  // URDF fixed-axis rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
  t.linear() = (Eigen::AngleAxisd(origin.rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(origin.rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(origin.rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = origin.xyz;
  return t;
}

namespace {

std::uint64_t next_arm_id() noexcept {
  static std::atomic<std::uint64_t> last{0};
  return last.fetch_add(1, std::memory_order_relaxed) + 1;
}

}  // namespace

Arm::Arm(const ArmDescription& d) : side_(d.side), id_(next_arm_id()) {
  for (int i = 0; i < kArmJoints; ++i) {
    const JointDescription& j = d.joints[i];
    const double n = j.axis.norm();
    if (!(std::abs(n - 1.0) < 1e-6)) {
      throw std::invalid_argument("joint " + j.name + ": axis must be a unit vector");
    }
    if (!(j.lower < j.upper)) throw std::invalid_argument("joint " + j.name + ": lower must be below upper");
    if (!(j.velocity > 0.0)) throw std::invalid_argument("joint " + j.name + ": velocity limit must be > 0");
    origin_[i] = to_pose(j.origin);
    axis_[i] = j.axis / n;
    axis_is_z_[i] = (axis_[i] - Eigen::Vector3d::UnitZ()).norm() < 1e-12;
    lower_[i] = j.lower;
    upper_[i] = j.upper;
    velocity_[i] = j.velocity;
  }
  origin_[0] = to_pose(d.mount) * origin_[0];
  middle_ = 0.5 * (lower_ + upper_);
  const Pose hand = to_pose(d.wrist_to_hand);
  tool_[static_cast<int>(ToolFrame::kWrist)] = Pose::Identity();
  tool_[static_cast<int>(ToolFrame::kHand)] = hand;
  tool_[static_cast<int>(ToolFrame::kGripper)] = hand * to_pose(d.hand_to_gripper);
  tool_[static_cast<int>(ToolFrame::kCamera)] = hand * to_pose(d.hand_to_camera);
}

bool Arm::within_limits(const JointVector& q) const noexcept {
  return (q.array() >= lower_.array()).all() && (q.array() <= upper_.array()).all();
}

}  // namespace kinematics
