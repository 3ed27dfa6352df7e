#include "daemon/config/robot_loader.hpp"

#include <cmath>

#include "daemon/config/config_error.hpp"
#include "daemon/config/config_reader.hpp"

namespace valved {

namespace {

using kinematics::Origin;

Eigen::Vector3d vec3(ConfigReader& r, std::string_view key, Range range) {
  const auto a = r.numbers<3>(key, range);
  return {a[0], a[1], a[2]};
}

Origin read_origin(ConfigReader r) {
  Origin o;
  o.xyz = vec3(r, "xyz", Range::closed(-5.0, 5.0));
  o.rpy = vec3(r, "rpy", Range::closed(-2.0 * M_PI, 2.0 * M_PI));
  r.finish();
  return o;
}

kinematics::JointDescription read_joint(ConfigReader r, bool named) {
  kinematics::JointDescription j;
  if (named) j.name = r.string("name");
  j.origin.xyz = vec3(r, "xyz", Range::closed(-5.0, 5.0));
  j.origin.rpy = vec3(r, "rpy", Range::closed(-2.0 * M_PI, 2.0 * M_PI));
  j.axis = vec3(r, "axis", Range::closed(-1.0, 1.0));
  if (std::abs(j.axis.norm() - 1.0) > 1e-6) r.fail("axis", "must be a unit vector");
  j.lower = r.number("lower", Range::closed(-2.0 * M_PI, 2.0 * M_PI));
  j.upper = r.number("upper", Range::closed(-2.0 * M_PI, 2.0 * M_PI));
  if (!(j.lower < j.upper)) {
    r.fail("lower", "must be below upper (" + std::to_string(j.upper) + "), got " + std::to_string(j.lower));
  }
  j.velocity = r.number("velocity", Range::positive());
  j.effort = r.number("effort", 1.0, Range::positive());
  r.finish();
  return j;
}

kinematics::ArmDescription read_arm(ConfigReader r, kinematics::Side side) {
  kinematics::ArmDescription a;
  a.side = side;
  a.mount = read_origin(r.child("mount"));
  auto joints = r.child_list("joints");
  if (joints.size() != kinematics::kArmJoints) {
    r.fail("joints", "expected 7 joints, got " + std::to_string(joints.size()));
  }
  for (int i = 0; i < kinematics::kArmJoints; ++i) a.joints[i] = read_joint(joints[i], true);
  a.wrist_to_hand = read_origin(r.child("wrist_to_hand"));
  a.hand_to_camera = read_origin(r.child("hand_to_camera"));
  a.hand_to_gripper = read_origin(r.child("hand_to_gripper"));
  r.finish();
  return a;
}

}  // namespace

kinematics::RobotDescription load_robot_description(const std::string& path) {
  const YamlNode root = parse_yaml_file(path);
  ConfigReader r(root, path, "");
  kinematics::RobotDescription d;
  {
    ConfigReader arms = r.child("arms");
    d.arms[0] = read_arm(arms.child("left"), kinematics::Side::kLeft);
    d.arms[1] = read_arm(arms.child("right"), kinematics::Side::kRight);
    arms.finish();
  }
  {
    ConfigReader head = r.child("head");
    d.head.pan = read_joint(head.child("pan"), false);
    d.head.pan.name = "head_pan";
    d.head.head_to_camera = read_origin(head.child("head_to_camera"));
    head.finish();
  }
  {
    ConfigReader g = r.child("gripper");
    d.finger_thickness = g.number("finger_thickness", Range::open_closed(0.0, 0.1));
    d.finger_width = g.number("finger_width", Range::open_closed(0.0, 0.2));
    g.finish();
  }
  const auto neutral =
      r.number_list("neutral", kinematics::kArmJoints, Range::closed(-2.0 * M_PI, 2.0 * M_PI));
  for (int i = 0; i < kinematics::kArmJoints; ++i) {
    const auto& j = d.arms[0].joints[i];
    if (neutral[i] < j.lower || neutral[i] > j.upper) {
      r.fail("neutral",
             "joint " + std::to_string(i) + " (" + std::to_string(neutral[i]) + ") is outside its limits");
    }
    d.neutral[i] = neutral[i];
  }
  r.finish();
  return d;
}

kinematics::RobotDescription load_robot(const Config& config) {
  kinematics::RobotDescription d = load_robot_description(config.robot.model);
  auto mount = [](const CameraMountConfig& m, kinematics::ArmDescription& arm) {
    if (!m.set) return;
    arm.hand_to_camera.xyz = {m.xyz[0], m.xyz[1], m.xyz[2]};
    arm.hand_to_camera.rpy = {m.rpy[0], m.rpy[1], m.rpy[2]};
  };
  mount(config.hand_camera.left, d.arms[0]);
  mount(config.hand_camera.right, d.arms[1]);
  return d;
}

}  // namespace valved
