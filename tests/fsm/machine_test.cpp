// The operating procedure of sec. 4, fed synthetic inputs tick by tick: what is not one step's
// own (commands, pause and resume, faults, stale data, timeouts, the names of states, reasons and
// phases). Each step's own tests are in the *_steps_test.cpp beside this file.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "machine_driver.hpp"

using namespace machine_test;

TEST(Machine, StartsIdleAndHoldsWithoutAJob) {
  Driver d;
  d.tick(50);
  EXPECT_EQ(d.m.state(), State::kIdle);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kHold);
  EXPECT_FALSE(d.out.head.move && d.out.head.speed_rad_s > 0.0);
}

TEST(Machine, TargetCommandIsAcknowledgedAndStartsHeadSearch) {
  Driver d;
  d.target(1, 3);
  d.tick();
  EXPECT_TRUE(d.last_ack.accepted);
  EXPECT_EQ(d.last_ack.command_id, d.command_id);
  EXPECT_EQ(d.m.state(), State::kHeadSearch);
  EXPECT_EQ(d.last_transition.reason, Reason::kNewJob);
  EXPECT_EQ(d.m.job().valve.valve, 3);
}

TEST(Machine, StaleHandDataHoldsTheArmAndReportsIt) {
  Driver d;
  d.run_to(State::kZoom);
  d.hand_sees(Side::kLeft, false);
  d.tick(3);
  ASSERT_EQ(d.out.arm.mode, ArmMode::kPose);
  d.in.hands[0].fresh = false;
  d.tick();
  EXPECT_EQ(d.out.arm.mode, ArmMode::kHold);
  EXPECT_TRUE(d.m.holding_for_stale_data());
  EXPECT_EQ(d.last_notice, Reason::kStaleMeasurement);
  d.tick(20);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kHold);
  d.in.hands[0].fresh = true;
  d.tick();
  EXPECT_EQ(d.out.arm.mode, ArmMode::kPose);
  EXPECT_FALSE(d.m.holding_for_stale_data());
}

TEST(Machine, StaleHeadDataHoldsTheHead) {
  Driver d;
  d.target(1, 1);
  d.tick();
  d.head_sees(0, false, 0.0);
  d.tick(5);
  EXPECT_GT(d.out.head.speed_rad_s, 0.0);
  d.in.head.fresh = false;
  d.tick();
  EXPECT_EQ(d.out.head.speed_rad_s, 0.0);
}

TEST(Machine, BadCommandsAreRejectedWithAReasonAndChangeNothing) {
  Driver d;
  d.run_to(State::kZoom);
  d.reach_after = 1000000;
  d.tick();
  const State before = d.m.state();
  const int queued = d.m.queue().size();
  d.target(3, 1);
  d.tick();
  EXPECT_FALSE(d.last_ack.accepted);
  EXPECT_STREQ(d.last_ack.why, "unknown panel");
  d.target(1, 9);
  d.tick();
  EXPECT_STREQ(d.last_ack.why, "unknown valve");
  d.target(1, 1, kinematics::Direction::kClockwise, -1.0);
  d.tick();
  EXPECT_STREQ(d.last_ack.why, "turn angle out of range");
  d.target(1, 1, kinematics::Direction::kClockwise, std::nan(""));
  d.tick();
  EXPECT_STREQ(d.last_ack.why, "turn angle out of range");
  d.command(CommandKind::kResume);
  d.tick();
  EXPECT_FALSE(d.last_ack.accepted);
  EXPECT_STREQ(d.last_ack.why, "not paused");
  EXPECT_EQ(d.m.state(), before);
  EXPECT_EQ(d.m.queue().size(), queued);
}

TEST(Machine, PauseHoldsAndResumeContinuesWhereItWas) {
  Driver d;
  d.reach_after = 1000;
  d.run_to(State::kArmSearch);
  d.tick(3);
  d.command(CommandKind::kPause);
  d.tick();
  EXPECT_TRUE(d.last_ack.accepted);
  EXPECT_EQ(d.m.state(), State::kPaused);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kHold);
  d.command(CommandKind::kPause);
  d.tick();
  EXPECT_FALSE(d.last_ack.accepted);
  d.command(CommandKind::kResume);
  d.tick();
  EXPECT_TRUE(d.last_ack.accepted);
  EXPECT_EQ(d.m.state(), State::kArmSearch);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kPose);
}

TEST(Machine, AbortWithoutAJobIsRejected) {
  Driver d;
  d.command(CommandKind::kAbort);
  d.tick();
  EXPECT_FALSE(d.last_ack.accepted);
  EXPECT_STREQ(d.last_ack.why, "no job to abort");
}

TEST(Machine, StopHoldsAtOnceAndClearsTheQueue) {
  Driver d;
  d.run_to(State::kZoom);
  d.target(1, 3);
  d.tick();
  d.command(CommandKind::kStop);
  d.tick();
  EXPECT_TRUE(d.last_ack.accepted);
  EXPECT_EQ(d.m.state(), State::kIdle);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kHold);
  EXPECT_TRUE(d.m.queue().empty());
  EXPECT_EQ(d.last_result.reason, Reason::kStopCommand);
}

TEST(Machine, FaultHoldsUntilClearedAndResumed) {
  Driver d;
  d.run_to(State::kZoom);
  d.in.faults = 1;
  d.tick();
  EXPECT_EQ(d.m.state(), State::kFault);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kHold);
  d.command(CommandKind::kResume);
  d.tick();
  EXPECT_FALSE(d.last_ack.accepted);
  EXPECT_STREQ(d.last_ack.why, "fault still active");
  d.in.faults = 0;
  d.tick(10);
  EXPECT_EQ(d.m.state(), State::kFault);  // clearing alone does not move the arm
  d.command(CommandKind::kResume);
  d.tick();
  EXPECT_TRUE(d.last_ack.accepted);
  EXPECT_EQ(d.m.state(), State::kAborting);
  ASSERT_TRUE(d.until(State::kIdle));
  EXPECT_EQ(d.last_result.reason, Reason::kFault);
}

TEST(Machine, StepTimeoutAbortsTheJob) {
  Driver d;
  d.reach_after = 1000000;
  d.run_to(State::kArmSearch);
  const double t0 = d.in.t;
  ASSERT_TRUE(d.until(State::kAborting, 3000));
  EXPECT_EQ(d.last_transition.reason, Reason::kArmSearchTimeout);
  EXPECT_NEAR(d.in.t - t0, d.m.params().step_timeout_s, 0.1);
  d.reach_after = 3;
  ASSERT_TRUE(d.until(State::kIdle));
  EXPECT_EQ(d.last_result.reason, Reason::kArmSearchTimeout);
}

TEST(Machine, EveryTimedStepTimesOutWithItsOwnReason) {
  const State timed[] = {State::kArmSearch, State::kZoom,     State::kPoseEstimation,
                         State::kAlignment, State::kApproach, State::kTurn,
                         State::kRetract,   State::kReturn,   State::kPark};
  std::vector<Reason> seen;
  for (const State s : timed) {
    const Reason r = fsm::step_timeout(s);
    EXPECT_TRUE(fsm::is_step_timeout(r)) << fsm::to_string(s);
    EXPECT_EQ(std::count(seen.begin(), seen.end(), r), 0) << fsm::to_string(r);
    seen.push_back(r);
  }
  // The states without a timeout have none.
  for (const State s :
       {State::kIdle, State::kHeadSearch, State::kWait, State::kPaused, State::kFault, State::kAborting}) {
    EXPECT_EQ(fsm::step_timeout(s), Reason::kNone) << fsm::to_string(s);
  }
  EXPECT_FALSE(fsm::is_step_timeout(Reason::kNone));
}

TEST(Machine, AJobBothArmsFailedAtFailsWithTheStepTheyFailedAt) {
  // Each reason an arm gives the valve away for ends, with the other arm tried, in a reason of
  // its own step: none of them shared.
  EXPECT_EQ(fsm::no_arm_left(Reason::kLookingPoseUnreachable), Reason::kNoArmReachesLookingPose);
  EXPECT_EQ(fsm::no_arm_left(Reason::kZoomUnreachable), Reason::kNoArmReachesZoomPose);
  EXPECT_EQ(fsm::no_arm_left(Reason::kNoGripReachable), Reason::kNoArmReachesGrip);
  EXPECT_EQ(fsm::no_arm_left(Reason::kLastGripBlocked), Reason::kNoArmCanInsert);
  for (int r = 0; r < fsm::kReasonCount; ++r) {
    const auto reason = static_cast<Reason>(r);
    if (fsm::swaps_arm(reason)) {
      EXPECT_TRUE(fsm::is_no_arm_left(fsm::no_arm_left(reason))) << r;
    }
  }
}

TEST(Machine, EveryStateAndReasonPrintsAsAWord) {
  for (int s = 0; s < fsm::kStateCount; ++s) {
    EXPECT_STRNE(fsm::to_string(static_cast<State>(s)), "unknown");
  }
  EXPECT_STREQ(fsm::to_string(Reason::kMultipleLitValves), "multiple_lit_valves");
  // One name per reason, none shared: each names one event.
  std::vector<std::string> reasons;
  for (int r = 0; r < fsm::kReasonCount; ++r) {
    const std::string name = fsm::to_string(static_cast<Reason>(r));
    EXPECT_NE(name, "unknown") << r;
    EXPECT_EQ(std::count(reasons.begin(), reasons.end(), name), 0) << name;
    reasons.push_back(name);
  }
  for (int p = 1; p < fsm::kPhaseCount; ++p) {
    const std::string name = fsm::to_string(static_cast<fsm::Phase>(p));
    EXPECT_NE(name, "unknown") << p;
    EXPECT_NE(name.find('/'), std::string::npos) << name;
  }
  EXPECT_EQ(fsm::paper_step(State::kZoom), 3);
  EXPECT_EQ(fsm::paper_step(State::kTurn), 6);
}

TEST(Machine, StatusShowsTheStateAndItsPhase) {
  Driver d;
  d.target(1, 2);
  ASSERT_TRUE(d.until(State::kHeadSearch));
  EXPECT_EQ(d.m.phase(), fsm::Phase::kNone);
  EXPECT_STREQ(fsm::status_name(d.m.state(), d.m.phase()), "head_search");
  d.head_sees(1, true, 0.4);
  d.hand_sees(Side::kLeft);
  std::vector<std::string> seen;
  for (int i = 0; i < 5000 && d.m.state() != State::kWait; ++i) {
    d.tick();
    const std::string name = fsm::status_name(d.m.state(), d.m.phase());
    // Every phase belongs to the state it is shown with.
    EXPECT_EQ(name.rfind(fsm::to_string(d.m.state()), 0), 0u) << name;
    if (seen.empty() || seen.back() != name) seen.push_back(name);
  }
  ASSERT_EQ(d.m.state(), State::kWait);
  for (const char* expected : {"arm_search/looking", "zoom_centralization/in", "alignment_corrections/pose",
                               "retract/out", "return/back_off", "return/joint_way_back"}) {
    EXPECT_NE(std::find(seen.begin(), seen.end(), expected), seen.end()) << expected;
  }
}
