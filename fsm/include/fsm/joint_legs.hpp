#pragma once
/// fsm::joint_legs: the straight joint-space legs a planned move takes to its posture.
/// RT-safe: no allocation.

#include <array>

#include "kinematics/types.hpp"

namespace fsm {

/// How a joint-space move swings the arm across the front (an arm from its park to the other
/// panel): straight in joint space the hand unfolds on the way, 0.8-0.9 m out at the panels'
/// height, where their wheels stand. A move that turns s0 by more than `s0_rad` first lifts the
/// upper arm to `s1_rad` (negative: up) and bends the elbow to at least `e1_rad`, swings so (the
/// hand passes high, over the panels), and unfolds at the end.
struct SwingPosture {
  double s0_rad = 1.5;
  double s1_rad = -1.9;
  double e1_rad = 2.0;
};

/// A joint-space move as straight legs, the last ending at the goal.
struct JointLegs {
  std::array<kinematics::JointVector, 3> q{};
  int count = 0;
};

/// The legs from `from` to `to`: one straight leg, or lift, swing (the goal's heading and wrist,
/// the lifted shoulder, upper-arm roll and elbow) and unfold. Joint order: s0 s1 e0 e1 w0 w1 w2.
JointLegs joint_legs(const kinematics::JointVector& from, const kinematics::JointVector& to,
                     const SwingPosture& swing) noexcept;

}  // namespace fsm
