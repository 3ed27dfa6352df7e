// Step 3 (fsm/src/steps/zoom_step.cpp): zoom and centring, the reach check and a zoom that stops
// short.
#include <algorithm>
#include <cmath>
#include <vector>

#include "machine_driver.hpp"

using namespace machine_test;

TEST(Machine, ZoomLosingTheWheelOnceLooksAgainAndEstimatesFromThereIfNearEnough) {
  Driver d;
  d.run_to(State::kZoom);
  d.hand_sees_nothing(Side::kLeft);
  ASSERT_TRUE(d.until(State::kArmSearch));
  EXPECT_EQ(d.last_transition.reason, Reason::kLedsLostInZoom);
  EXPECT_EQ(d.m.active_arm(), Side::kLeft);
  d.hand_sees(Side::kLeft);  // 0.4 m away: within zoom_limit_factor * d
  ASSERT_TRUE(d.until(State::kPoseEstimation, 500));
  EXPECT_EQ(d.last_transition.reason, Reason::kSeenNearEnough);
}

TEST(Machine, ZoomLosingTheWheelTwiceIsALostValve) {
  Driver d;
  d.run_to(State::kZoom);
  d.hand_sees_nothing(Side::kLeft);
  ASSERT_TRUE(d.until(State::kArmSearch));
  // Seen again, but from too far to estimate: a second zoom, which loses it again.
  d.hand_sees(Side::kLeft);
  d.in.hands[0].p_cam =
      Eigen::Vector3d(0.0, 0.0, 2.0 * d.m.params().zoom_limit_factor * d.m.params().zoom_distance_m);
  ASSERT_TRUE(d.until(State::kZoom, 500));
  d.hand_sees_nothing(Side::kLeft);
  ASSERT_TRUE(d.until(State::kHeadSearch));
  EXPECT_EQ(d.last_transition.reason, Reason::kLedsLostInZoom);
}

TEST(Machine, ZoomWithoutAViaGoesStraightToItsDistance) {
  fsm::MachineParams p = Driver::params();
  p.zoom_via_m = 0.0;
  Driver d(p);
  d.run_to(State::kZoom);
  const Eigen::Vector3d valve(0.8, 0.3, 0.1);
  EXPECT_NEAR((d.out.arm.target.translation() - valve).norm(), p.zoom_distance_m, 1e-9);
}

TEST(Machine, ZoomWaitsUntilCentredThenEstimatesAndFilters) {
  Driver d;
  d.run_to(State::kZoom);
  d.hand_sees(Side::kLeft, false);
  d.tick(50);
  EXPECT_EQ(d.m.state(), State::kZoom);  // reached but not centred
  d.hand_sees(Side::kLeft, true);
  ASSERT_TRUE(d.until(State::kPoseEstimation, 20));
  EXPECT_EQ(d.out.arm.mode, ArmMode::kHold);
  ASSERT_TRUE(d.until(State::kAlignment, 100));
  EXPECT_EQ(d.last_transition.reason, Reason::kEstimateReady);
  const auto& e = d.m.estimate();
  ASSERT_TRUE(e.valid);
  EXPECT_LT((e.p_base - Eigen::Vector3d(0.8, 0.3, 0.1)).norm(), 1e-9);
  // Alignment: the gripper on the normal line at the standoff, pointing into the wheel.
  EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kGripper);
  const Eigen::Vector3d pre = e.p_base + d.m.params().approach_standoff_m * e.n_base;
  EXPECT_LT((d.out.arm.target.translation() - pre).norm(), 1e-9);
  EXPECT_LT((d.out.arm.target.linear().col(2) + e.n_base).norm(), 1e-9);
}

TEST(Machine, ZoomShortOfItsDistanceEstimatesWhenCloseEnoughElseTriesTheOtherArm) {
  for (double distance : {0.3, 0.9}) {
    Driver d;
    d.run_to(State::kZoom);
    d.in.hands[0].p_cam = Eigen::Vector3d(0.02, 0.01, distance);  // where the arm stopped
    d.unreachable = true;
    d.tick(distance < 0.6 ? 10 : 20);  // far: a second stall, in joint space, before the other arm
    if (distance < d.m.params().zoom_limit_factor * d.m.params().zoom_distance_m) {
      EXPECT_EQ(d.m.state(), State::kPoseEstimation) << distance;
      EXPECT_EQ(d.last_transition.reason, Reason::kZoomLimited);
    } else {
      // This arm is parked out of the way, then the other works across.
      EXPECT_EQ(d.m.state(), State::kPark) << distance;
      EXPECT_EQ(d.last_transition.reason, Reason::kZoomUnreachable);
      d.unreachable = false;
      ASSERT_TRUE(d.until(State::kArmSearch, 500));
      EXPECT_EQ(d.m.active_arm(), Side::kRight);
    }
  }
}

TEST(Machine, AZoomConvergedShortOfCentringEstimatesFromWhereItStandsInsteadOfTimingOut) {
  // The pose servo converges within the coarse tolerance while a joint limit holds the camera a
  // few mm off the wheel's axis: never centred within the fine tolerance, the step ran to its
  // timeout and failed the job.
  Driver d;
  d.run_to(State::kZoom);
  d.in.hands[0].p_cam = Eigen::Vector3d(0.006, 0.0, 0.26);  // converged, 6 mm off centre
  int ticks = 0;
  for (; ticks < 500 && d.m.state() == State::kZoom; ++ticks) d.tick();
  EXPECT_GT(ticks, 100);  // 2 s: centring may still come
  EXPECT_EQ(d.m.state(), State::kPoseEstimation) << fsm::to_string(d.m.state());
  EXPECT_EQ(d.last_transition.reason, Reason::kZoomSettledOffCentre)
      << fsm::to_string(d.last_transition.reason);
  // A wheel seen centred goes on at once, as before.
  Driver c;
  c.run_to(State::kZoom);
  for (int i = 0; i < 100 && c.m.state() == State::kZoom; ++i) c.tick();
  EXPECT_EQ(c.m.state(), State::kPoseEstimation);
  EXPECT_EQ(c.last_transition.reason, Reason::kCentred);
}

TEST(Machine, ZoomAsksWhetherTheArmCanAlignAndSwapsToTheOtherWhenOnlyItCan) {
  Driver d;
  d.run_to(State::kZoom);
  d.reach_after = 1000000;  // the zoom keeps going while the core answers
  ASSERT_EQ(d.m.active_arm(), Side::kLeft);
  // No question before the estimate has settled, then one about this arm's step 5.
  bool asked = false;
  for (int i = 0; i < 100 && !asked; ++i) {
    d.tick();
    asked = d.out.reach.ask;
  }
  ASSERT_TRUE(asked);
  EXPECT_GT(d.m.params().reach_check_after_s, 0.0);
  EXPECT_EQ(d.out.reach.side, Side::kLeft);
  EXPECT_EQ(d.out.reach.rolls, d.m.params().spoke_count);
  // Step 5's pose: on the valve's normal at the standoff, pointing into it; the line ends inside.
  const Eigen::Vector3d p0(0.8, 0.3, 0.1);
  EXPECT_LT(
      (d.out.reach.target.translation() - (p0 - d.m.params().approach_standoff_m * Eigen::Vector3d::UnitX()))
          .norm(),
      1e-9);
  EXPECT_GT(d.out.reach.line_end.translation().x(), p0.x());
  // "No" for this arm: the other is asked; "yes" for it: the machine swaps before zooming on.
  d.in.reach = {true, Side::kLeft, false};
  d.tick();
  d.in.reach = {};
  EXPECT_TRUE(d.out.reach.ask);
  EXPECT_EQ(d.out.reach.side, Side::kRight);
  d.in.reach = {true, Side::kRight, true};
  d.tick();
  d.in.reach = {};
  EXPECT_EQ(d.m.state(), State::kPark);
  EXPECT_EQ(d.last_transition.reason, Reason::kOtherArmRoomier);
  d.reach_after = 3;
  ASSERT_TRUE(d.until(State::kArmSearch, 500));
  EXPECT_EQ(d.m.active_arm(), Side::kRight);
}

TEST(Machine, AZoomStalledFarFromTheWheelIsRetriedOnceInJointSpaceBeforeTheOtherArm) {
  Driver d;
  d.run_to(State::kZoom);
  d.in.hands[0].p_cam = Eigen::Vector3d(0.02, 0.01, 0.9);  // too far to estimate from
  d.unreachable = true;
  for (int i = 0; i < 50 && !d.out.arm.joint_space; ++i) d.tick();
  EXPECT_EQ(d.m.state(), State::kZoom);
  EXPECT_EQ(d.m.active_arm(), Side::kLeft);
  EXPECT_TRUE(d.out.arm.plan);
  EXPECT_TRUE(d.out.arm.joint_space);
  for (int i = 0; i < 50 && d.m.state() == State::kZoom; ++i) d.tick();
  EXPECT_EQ(d.m.state(), State::kPark);
  d.unreachable = false;
  ASSERT_TRUE(d.until(State::kArmSearch, 500));
  EXPECT_EQ(d.m.active_arm(), Side::kRight);
}

TEST(Machine, ZoomKeepsItsArmWhenItCanAlign) {
  Driver d;
  ASSERT_TRUE(d.zoom_until_reach_asked());
  d.in.reach = {true, Side::kLeft, true, d.m.params().reach_good_margin};
  d.tick();
  d.in.reach = {};
  EXPECT_FALSE(d.out.reach.ask);
  d.tick(100);
  EXPECT_EQ(d.m.state(), State::kZoom);
  EXPECT_EQ(d.m.active_arm(), Side::kLeft);
}

TEST(Machine, AnArmThatReachesOnlyAtItsLimitsGivesTheValveToARoomierOne) {
  // A wheel at the edge of the left arm's space: its posture at 0.015 of its range from a limit;
  // its alignment servoed 40 s and ended unreachable, where the right arm had room (0.19).
  const double good = Driver::params().reach_good_margin;
  ASSERT_GT(good, 0.0);
  for (const double other_margin : {good, good * 0.5}) {
    Driver d;
    ASSERT_TRUE(d.zoom_until_reach_asked());
    d.in.reach = {true, Side::kLeft, true, 0.3 * good};
    d.tick();
    d.in.reach = {};
    ASSERT_TRUE(d.out.reach.ask);  // the other arm is asked too
    EXPECT_EQ(d.out.reach.side, Side::kRight);
    d.in.reach = {true, Side::kRight, true, other_margin};
    d.tick();
    d.in.reach = {};
    if (other_margin >= good) {
      EXPECT_EQ(d.m.state(), State::kPark);  // this one parks, the other takes the valve
      EXPECT_EQ(d.last_transition.reason, Reason::kOtherArmRoomier);
    } else {
      d.tick(100);  // no roomier: this arm goes on, its posture is still one
      EXPECT_EQ(d.m.state(), State::kZoom);
      EXPECT_EQ(d.m.active_arm(), Side::kLeft);
    }
  }
}
