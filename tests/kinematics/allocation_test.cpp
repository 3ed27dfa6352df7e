// The control cycle's calls must not touch the heap: counted with valved_test_alloc.

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "kinematics/control_law.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/head.hpp"
#include "kinematics/jacobian.hpp"
#include "kinematics/joint_turn.hpp"
#include "kinematics/line_reference.hpp"
#include "test_robot.hpp"

namespace {

using kinematics::JointVector;
using kinematics::ToolFrame;

TEST(Allocation, FkJacobianAndControlStepDoNotAllocate) {
  const kinematics::Arm& a = kinematics_test::arm(kinematics::Side::kLeft);
  const kinematics::Head head(kinematics_test::robot().head);
  const kinematics::ControllerParams p;
  kinematics::ArmData data;
  JointVector q;
  q << 1.6, -0.55, 0.1, 0.75, 0.0, 1.26, 3.0;  // near limits: the saturation rounds run too
  kinematics::Pose target = kinematics::forward(a, data, JointVector::Zero(), ToolFrame::kGripper);
  target.translation().x() += 0.5;
  const kinematics::LineReference line(target, Eigen::Vector3d::UnitZ(), 0.1, 0.05);
  double sink = 0.0;
  testing_support::AllocationScope scope;
  for (int k = 0; k < 100; ++k) {
    sink += kinematics::forward(a, data, q, ToolFrame::kCamera).translation().x();
    sink += kinematics::jacobian(a, data, q, ToolFrame::kGripper)(0, 0);
    const auto s = kinematics::control_step(a, data, p, q, target, ToolFrame::kGripper);
    const auto t =
        kinematics::control_step(a, data, p, q, line.pose(0.5), ToolFrame::kGripper, line.twist(0.5));
    sink += s.qdot.sum() + t.qdot.sum() + static_cast<double>(s.held_joints);
    const auto plan = kinematics::plan_turn(a, p, q, 1.0, kinematics::Direction::kCounterClockwise);
    sink += kinematics::turn_step(a, p, q, plan, 0.5, 3.0)[6];
    sink += head.camera_pose(0.1).translation().x() +
            kinematics::head_pan_step(head, 0.0, 1.0, 0.4, 0.02).position_rad;
    q += s.qdot * p.period_s;
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(Allocation, TheCounterSeesAnAllocation) {
  testing_support::AllocationScope scope;
  auto* v = new std::vector<double>(10);
  EXPECT_GE(scope.count(), 1u);
  delete v;
}

}  // namespace
