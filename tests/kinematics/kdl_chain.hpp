#pragma once
// A KDL chain built straight from an ArmDescription with KDL's own types (KDL::Rotation::RPY is
// the URDF convention), independent of kinematics::Arm, so agreement between the two checks it.

#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/joint.hpp>
#include <kdl/segment.hpp>

#include "kinematics/robot_description.hpp"
#include "kinematics/types.hpp"

namespace kinematics_test {

inline KDL::Frame kdl_frame(const kinematics::Origin& o) {
  return KDL::Frame(KDL::Rotation::RPY(o.rpy.x(), o.rpy.y(), o.rpy.z()),
                    KDL::Vector(o.xyz.x(), o.xyz.y(), o.xyz.z()));
}

/// base -> tool chain: a fixed mount segment, then one revolute segment per joint.
inline KDL::Chain kdl_chain(const kinematics::ArmDescription& d, kinematics::ToolFrame tool) {
  KDL::Chain chain;
  chain.addSegment(KDL::Segment("mount", KDL::Joint(KDL::Joint::None),
                                kdl_frame(d.mount) * kdl_frame(d.joints[0].origin)));
  KDL::Frame hand_to_tool = KDL::Frame::Identity();
  if (tool == kinematics::ToolFrame::kGripper) hand_to_tool = kdl_frame(d.hand_to_gripper);
  if (tool == kinematics::ToolFrame::kCamera) hand_to_tool = kdl_frame(d.hand_to_camera);
  const KDL::Frame wrist_to_tool = tool == kinematics::ToolFrame::kWrist
                                       ? KDL::Frame::Identity()
                                       : kdl_frame(d.wrist_to_hand) * hand_to_tool;
  for (int i = 0; i < kinematics::kArmJoints; ++i) {
    const auto& j = d.joints[i];
    const KDL::Frame tip = i + 1 < kinematics::kArmJoints ? kdl_frame(d.joints[i + 1].origin) : wrist_to_tool;
    chain.addSegment(
        KDL::Segment(j.name,
                     KDL::Joint(j.name, KDL::Vector::Zero(), KDL::Vector(j.axis.x(), j.axis.y(), j.axis.z()),
                                KDL::Joint::RotAxis),
                     tip));
  }
  return chain;
}

}  // namespace kinematics_test
