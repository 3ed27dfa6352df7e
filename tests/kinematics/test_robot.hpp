#pragma once
// The robot model every kinematics test uses: the project's own etc/robot/baxter.yaml, loaded
// with the daemon's loader, so the tests check the file the daemon runs with.

#include <random>

#include "daemon/config/robot_loader.hpp"
#include "kinematics/arm.hpp"

namespace kinematics_test {

inline const kinematics::RobotDescription& robot() {
  static const kinematics::RobotDescription d =
      valved::load_robot_description(VALVED_SOURCE_DIR "/etc/robot/baxter.yaml");
  return d;
}

inline const kinematics::Arm& arm(kinematics::Side side) {
  static const kinematics::Arm left(robot().arm(kinematics::Side::kLeft));
  static const kinematics::Arm right(robot().arm(kinematics::Side::kRight));
  return side == kinematics::Side::kLeft ? left : right;
}

/// Uniform in [lower + inset * range, upper - inset * range] for every joint.
inline kinematics::JointVector random_joints(const kinematics::Arm& a, std::mt19937_64& rng,
                                             double inset = 0.0) {
  kinematics::JointVector q;
  for (int i = 0; i < kinematics::kArmJoints; ++i) {
    const double range = a.upper()[i] - a.lower()[i];
    std::uniform_real_distribution<double> u(a.lower()[i] + inset * range, a.upper()[i] - inset * range);
    q[i] = u(rng);
  }
  return q;
}

}  // namespace kinematics_test
