// The daemon's planner thread: it answers from its own thread what fsm::Planner answers, one
// answer per channel, and a full queue refuses a request instead of blocking the control thread.
#include "daemon/drivers/planner_thread.hpp"

#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "core_model.hpp"
#include "kinematics/forward_kinematics.hpp"

namespace {

using kinematics::JointVector;

class PlannerThreadTest : public ::testing::Test, protected testing_support::CoreModel {
 protected:
  /// The left gripper's pose `ahead_m` in front of where it is at neutral.
  kinematics::Pose ahead(double ahead_m) {
    kinematics::ArmData data;
    kinematics::Pose p = kinematics::forward(left, data, neutral, kinematics::ToolFrame::kGripper);
    p.translation() += ahead_m * p.linear().col(2);
    return p;
  }

  fsm::PlanRequest posture(std::uint32_t id, double ahead_m) {
    fsm::PlanRequest r;
    r.id = id;
    r.kind = fsm::PlanKind::kPosture;
    r.q = neutral;
    r.other = {Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, -1, 0.1), Eigen::Vector3d(0, -1, 0.2),
               Eigen::Vector3d(0, -1, 0.3)};  // the other arm far away
    r.apart_m = 1.0;
    r.motion.mode = fsm::ArmMode::kPose;
    r.motion.plan = true;
    r.motion.target = ahead(ahead_m);
    return r;
  }

  fsm::PlanRequest reach(std::uint32_t id) {
    fsm::PlanRequest r;
    r.id = id;
    r.kind = fsm::PlanKind::kReach;
    r.q = neutral;
    r.reach.ask = true;
    r.reach.target = ahead(0.05);
    r.reach.line_end = ahead(0.15);
    r.reach.rolls = 2;
    r.reach.roll_step_rad = 1.5707963;
    r.reach.good_margin = 0.3;
    return r;
  }

  /// Polls take() as the control thread does, up to 10 s.
  static bool wait_for(valved::PlannerThread& p, fsm::PlanChannel c, std::uint32_t id, fsm::PlanAnswer& a) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < deadline) {
      if (p.take(c, id, a)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return false;
  }

  /// Until every request posted is answered (the count follows the answer), up to 10 s.
  static bool wait_idle(const valved::PlannerThread& p) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!p.idle() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return p.idle();
  }
};

}  // namespace

TEST_F(PlannerThreadTest, AnswersFromItsThreadWhatThePlannerAnswers) {
  valved::PlannerThread thread(left, right, params);
  fsm::Planner planner(left, right, params);
  thread.start(0);
  ASSERT_TRUE(thread.running());
  const fsm::PlanRequest p = posture(11, 0.05);
  const fsm::PlanRequest q = reach(12);
  ASSERT_TRUE(thread.post(p));
  ASSERT_TRUE(thread.post(q));
  fsm::PlanAnswer pa, qa;
  ASSERT_TRUE(wait_for(thread, fsm::PlanChannel::kMotion, 11, pa));
  ASSERT_TRUE(wait_for(thread, fsm::PlanChannel::kReach, 12, qa));
  EXPECT_FALSE(thread.take(fsm::PlanChannel::kMotion, 10, pa));  // an answer names its request
  EXPECT_TRUE(wait_idle(thread));
  EXPECT_EQ(thread.answered(), 2u);

  const fsm::PlanAnswer pe = planner.solve(p), qe = planner.solve(q);
  EXPECT_TRUE(pa.plan.found);
  EXPECT_EQ(pa.plan.found, pe.plan.found);
  EXPECT_EQ(pa.plan.joint_move, pe.plan.joint_move);
  EXPECT_EQ(pa.plan.q, pe.plan.q);
  EXPECT_EQ(pa.retreat, pe.retreat);
  EXPECT_TRUE(qa.reach.answered);
  EXPECT_EQ(qa.reach.reachable, qe.reach.reachable);
  EXPECT_EQ(qa.reach.margin, qe.reach.margin);
  thread.stop();
  EXPECT_FALSE(thread.running());
}

TEST_F(PlannerThreadTest, AFullQueueRefusesARequestAndTakesItOnceThereIsRoom) {
  valved::PlannerThread thread(left, right, params);
  std::uint32_t id = 1;
  while (thread.post(posture(id, 0.02))) ++id;  // not started: nothing is taken off the queue
  EXPECT_EQ(id, 9u);                            // eight queued, the ninth refused
  EXPECT_FALSE(thread.idle());
  thread.start();
  fsm::PlanAnswer a;
  ASSERT_TRUE(wait_for(thread, fsm::PlanChannel::kMotion, 8, a));  // the newest answer wins its box
  EXPECT_TRUE(wait_idle(thread));
  EXPECT_TRUE(thread.post(posture(9, 0.02)));
  EXPECT_TRUE(wait_for(thread, fsm::PlanChannel::kMotion, 9, a));
}
