#include "fsm/joint_legs.hpp"

#include <algorithm>
#include <cmath>

namespace fsm {

JointLegs joint_legs(const kinematics::JointVector& from, const kinematics::JointVector& to,
                     const SwingPosture& swing) noexcept {
  JointLegs legs;
  if (!(std::abs(to[0] - from[0]) > swing.s0_rad)) {
    legs.q[0] = to;
    legs.count = 1;
    return legs;
  }
  kinematics::JointVector lift = from;
  lift[1] = std::min(from[1], swing.s1_rad);
  lift[3] = std::max(from[3], swing.e1_rad);
  kinematics::JointVector across = to;
  across[1] = lift[1];
  across[2] = lift[2];
  across[3] = lift[3];
  legs.q = {lift, across, to};
  legs.count = 3;
  return legs;
}

}  // namespace fsm
