// Step 6a-c (fsm/src/steps/insert_turn_steps.cpp): the line in, the turn, the retract and the
// look from the standoff after it.
#include <algorithm>
#include <cmath>
#include <vector>

#include "machine_driver.hpp"

using namespace machine_test;

/// Runs step 6b with the LEDs turning about the wheel normal (-x) to `short_rad` less than the
/// job's cw turn by the time the commanded turn is done; returns the driver after that.
void watch_a_turn(Driver& d, double short_rad) {
  d.reach_after = 60;
  d.run_to(State::kTurn);
  const Eigen::Vector3d n(-1, 0, 0);
  const double wheel_end = -(1.57 - short_rad);  // cw: negative about the normal
  for (int k = 1; k <= 61 && d.m.state() == State::kTurn; ++k) {
    d.in.hands[0].led_base =
        Eigen::AngleAxisd(wheel_end * std::min(1.0, (k - 1) / 59.0), n) * Eigen::Vector3d(0, 0, 1);
    d.tick();
  }
}

TEST(Machine, TurnSeenShortByLessThanThePlaySpreadTurnsOnByTheShortfall) {
  Driver d;
  watch_a_turn(d, 0.05);
  ASSERT_EQ(d.m.state(), State::kTurn);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kTurn);
  EXPECT_NEAR(std::abs(d.out.arm.turn_rad), 0.05, 0.01);
}

TEST(Machine, TurnSeenShortByMoreThanThePlayCouldExplainIsNotTurnedOn) {
  Driver d;
  watch_a_turn(d, 0.3);  // 17 deg: beyond max_turn_extra_rad, a bad view rather than a short turn
  EXPECT_EQ(d.m.state(), State::kRetract);
  EXPECT_EQ(d.last_transition.reason, Reason::kTurned);
}

TEST(Machine, ALineThatRunsIntoALimitBacksOutAndAlignsWithTheNextGrip) {
  Driver d;
  d.run_to(State::kAlignment);
  ASSERT_TRUE(d.until(State::kApproach));
  const Eigen::Matrix3d first = d.out.arm.target.linear();
  d.unreachable = true;
  ASSERT_TRUE(d.until(State::kRetract, 200));
  EXPECT_EQ(d.last_transition.reason, Reason::kLineBlocked);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kLine);
  d.unreachable = false;
  ASSERT_TRUE(d.until(State::kAlignment, 200));
  EXPECT_EQ(d.last_transition.reason, Reason::kNextGrip);
  // The next grip: the same axis into the wheel, the fingers a spoke further round.
  const Eigen::Matrix3d next = d.out.arm.target.linear();
  EXPECT_LT((next.col(2) - first.col(2)).norm(), 1e-9);
  const double roll = std::acos(std::clamp(next.col(1).dot(first.col(1)), -1.0, 1.0));
  EXPECT_NEAR(roll, 2.0 * M_PI / d.m.params().spoke_count, 1e-6);
  EXPECT_FALSE(d.last_result.happened);  // the job goes on
}

// Runs every grip's line of the active arm into a limit; false if a grip's approach never came
// or the machine stayed on a line that could not go on.
bool exhaust_grips(Driver& d) {
  for (int k = 0; k < d.m.params().spoke_count; ++k) {
    d.unreachable = false;
    if (!d.until(State::kApproach, 3000)) return false;
    d.unreachable = true;
    for (int i = 0; i < 200 && d.m.state() == State::kApproach; ++i) d.tick();
    d.unreachable = false;
    if (d.m.state() != State::kRetract && d.m.state() != State::kAborting) return false;
    if (k + 1 < d.m.params().spoke_count && !d.until(State::kAlignment, 3000)) return false;
  }
  return true;
}

TEST(Machine, ALineThatRunsIntoALimitWithEveryGripBacksOutForTheOtherArm) {
  Driver d;
  d.run_to(State::kAlignment);
  const kinematics::Side first = d.m.active_arm();
  ASSERT_TRUE(exhaust_grips(d));
  ASSERT_TRUE(d.until(State::kPark, 500));
  EXPECT_EQ(d.last_transition.from, State::kRetract);  // out of the wheel first, then parked
  EXPECT_EQ(d.last_transition.reason, Reason::kLastGripBlocked);
  ASSERT_TRUE(d.until(State::kArmSearch, 500));
  EXPECT_EQ(d.last_transition.reason, Reason::kArmParked);
  EXPECT_NE(d.m.active_arm(), first);
  EXPECT_FALSE(d.last_result.happened);  // the job goes on with the other arm
}

TEST(Machine, ALineThatRunsIntoALimitWithEveryGripOfBothArmsFailsTheJob) {
  Driver d;
  d.run_to(State::kAlignment);
  ASSERT_TRUE(exhaust_grips(d));
  ASSERT_TRUE(d.until(State::kArmSearch, 500));
  d.hand_sees(d.m.active_arm());  // the other arm's camera finds the wheel: search, zoom, estimate
  ASSERT_TRUE(d.until(State::kAlignment, 3000));
  ASSERT_TRUE(exhaust_grips(d));
  ASSERT_TRUE(d.until(State::kIdle, 3000));
  EXPECT_TRUE(d.last_result.happened);
  EXPECT_FALSE(d.last_result.success);
}

TEST(Machine, FullJobTurnsInTheCommandedDirectionAndReturns) {
  for (kinematics::Direction dir :
       {kinematics::Direction::kClockwise, kinematics::Direction::kCounterClockwise}) {
    Driver d;
    d.target(2, 4, dir, 1.2);
    d.tick();
    d.head_sees(1, true, -0.4);
    ASSERT_TRUE(d.until(State::kArmSearch));
    EXPECT_EQ(d.m.active_arm(), Side::kRight);
    d.hand_sees(Side::kRight);
    const kinematics::JointVector aligned_from =
        (kinematics::JointVector() << 0.1, -0.2, 0.3, 1.0, 0.2, 0.5, 0.4).finished();
    d.in.arms[1].q = aligned_from;  // the posture the robot reports when step 5 begins
    ASSERT_TRUE(d.until(State::kAlignment));
    d.in.arms[1].q.setZero();
    ASSERT_TRUE(d.until(State::kApproach));
    EXPECT_EQ(d.out.arm.mode, ArmMode::kLine);
    ASSERT_TRUE(d.until(State::kTurn));
    EXPECT_EQ(d.out.arm.mode, ArmMode::kTurn);
    const double turn = 1.2 + d.m.params().turn_play_rad;
    EXPECT_DOUBLE_EQ(d.out.arm.turn_rad, dir == kinematics::Direction::kClockwise ? turn : -turn);
    ASSERT_TRUE(d.until(State::kRetract));
    EXPECT_EQ(d.out.arm.mode, ArmMode::kLine);
    d.in.arms_apart_m = d.m.params().arm_near_m + 0.1;
    ASSERT_TRUE(d.until(State::kReturn));
    // Back off along the wheel's axis, then the way step 5 came (in joint space, to its starting
    // posture), out along the view axis as step 3 came in, then the looking pose. The other arm is far: the
    // back-off goes on to its end, though it closes on that arm.
    EXPECT_EQ(d.out.arm.mode, ArmMode::kLine);
    d.reach_after = 1000000;
    d.in.arms_apart_m = d.m.params().arm_near_m + 0.01;
    d.tick(10);
    EXPECT_EQ(d.out.arm.mode, ArmMode::kLine);
    d.reach_after = 3;
    for (int i = 0; i < 50 && d.out.arm.mode == ArmMode::kLine; ++i) d.tick();
    EXPECT_EQ(d.out.arm.mode, ArmMode::kJoint);
    EXPECT_EQ(d.out.arm.joint_target, aligned_from);
    for (int i = 0; i < 50 && d.out.arm.mode == ArmMode::kJoint; ++i) d.tick();
    // Back where step 3 ended: out along the camera's view axis, the way step 3 came in.
    ASSERT_EQ(d.out.arm.mode, ArmMode::kLine);
    EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kCamera);
    const kinematics::Pose& cam = d.in.arms[1].camera;
    EXPECT_TRUE(d.out.arm.target.translation().isApprox(cam.translation() -
                                                        d.m.params().zoom_via_m * cam.linear().col(2)));
    for (int i = 0; i < 50 && d.out.arm.mode == ArmMode::kLine; ++i) d.tick();
    EXPECT_EQ(d.out.arm.mode, ArmMode::kPose);
    EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kCamera);
    EXPECT_EQ(d.m.state(), State::kReturn);
    ASSERT_TRUE(d.until(State::kWait));
    EXPECT_TRUE(d.last_result.happened);
    EXPECT_TRUE(d.last_result.success);
    EXPECT_EQ(d.last_result.job.valve.panel, 2);
    // No more jobs: T_wait, then Idle.
    const double t0 = d.in.t;
    ASSERT_TRUE(d.until(State::kIdle));
    EXPECT_NEAR(d.in.t - t0, d.m.params().t_wait_s, 0.05);
    EXPECT_EQ(d.last_transition.reason, Reason::kNoMoreJobs);
  }
}

TEST(Machine, AWheelSeenShortFromTheStandoffIsGoneIntoAgainOnceForTheRest) {
  // Step 6c: most turns are not watched, and the fingers' free play spreads how far the wheel
  // goes (some 20 deg of play can leave the wheel 10 deg short). Back at the standoff the LEDs say.
  for (const double short_by : {0.3, 0.05}) {
    Driver d;
    ASSERT_GT(d.m.params().turn_verify_short_rad, 0.1);
    const double angle = 1.57;
    ASSERT_TRUE(d.right_arm_turns_to_retract(angle));
    d.in.hands[1].led_base = d.led_turned_cw(angle - short_by);
    for (int i = 0; i < 500 && d.m.state() == State::kRetract; ++i) d.tick();
    if (short_by < d.m.params().turn_verify_short_rad) {
      EXPECT_EQ(d.m.state(), State::kReturn) << short_by;
      continue;
    }
    ASSERT_EQ(d.m.state(), State::kPoseEstimation);
    EXPECT_EQ(d.last_transition.reason, Reason::kTurnShort);
    // A fresh estimate there, a grip between the spokes where they are now, the line, and a turn
    // of what is missing plus the play this wheel showed (the configured play and the shortfall:
    // the watched turn saw no slip), at most twice the configured.
    ASSERT_TRUE(d.until(State::kTurn));
    const double play = d.m.params().turn_play_rad;
    EXPECT_NEAR(d.out.arm.turn_rad, short_by + std::min(play + short_by, 2.0 * play), 1e-6);
    // Once: the next look from the standoff does not send it in again, whatever it sees.
    d.in.hands[1].led_base = d.led_before_turn;
    ASSERT_TRUE(d.until(State::kRetract));
    ASSERT_TRUE(d.until(State::kWait));
    EXPECT_TRUE(d.last_result.success);
  }
}

TEST(Machine, Step6cMeasuresTheTurnAgainstTheStandoffsViewNotStep4s) {
  // Seed 1083: step 4's roll, seen from afar and aslant, was 18 deg off; against it a wheel 23 deg
  // short looked 5 deg short. The standoff sees the wheel before the line from where it looks
  // after the turn, so the same error cancels.
  Driver d;
  const double angle = 1.57, step4_off = 0.3, short_by = 0.3;
  d.target(2, 4, kinematics::Direction::kClockwise, angle);
  d.tick();
  d.head_sees(1, true, -0.4);
  ASSERT_TRUE(d.until(State::kArmSearch));
  d.hand_sees(Side::kRight);
  const Eigen::Vector3d n = d.in.hands[1].n_base;
  const Eigen::Vector3d led = d.in.hands[1].led_base;
  d.in.hands[1].led_base = Eigen::AngleAxisd(step4_off, n) * led;  // steps 2-4 see it this way
  ASSERT_TRUE(d.until(State::kAlignment));
  d.in.hands[1].led_base = led;  // the standoff sees it as it is
  ASSERT_TRUE(d.until(State::kRetract));
  d.in.hands[1].led_base = Eigen::AngleAxisd(-(angle - short_by), n) * led;
  for (int i = 0; i < 500 && d.m.state() == State::kRetract; ++i) d.tick();
  EXPECT_EQ(d.m.state(), State::kPoseEstimation);
  EXPECT_EQ(d.last_transition.reason, Reason::kTurnShort);
}

TEST(Machine, Step6cLooksOnlyAtItsOwnWheelAndADarkenedOneIsDone) {
  // Turned far enough for the operator, a wheel goes dark and the next may light in the same view
  // (a make-up turn once went in for one wheel on its lit neighbour's LEDs). Another wheel's LEDs say nothing
  // of this one's turn; this one gone dark is done.
  for (const bool dark_later : {false, true}) {
    Driver d;
    ASSERT_TRUE(d.right_arm_turns_to_retract(1.57));
    const Eigen::Vector3d p = d.in.hands[1].p_base;
    d.in.hands[1].led_base = d.led_turned_cw(1.57 - 0.3);
    if (!dark_later) {
      d.in.hands[1].p_base = p + Eigen::Vector3d(0.0, 0.2, 0.0);  // a neighbour, lit
      for (int i = 0; i < 500 && d.m.state() == State::kRetract; ++i) d.tick();
      EXPECT_EQ(d.m.state(), State::kReturn);
      continue;
    }
    for (int i = 0; i < 500 && d.m.state() == State::kRetract; ++i) d.tick();
    ASSERT_EQ(d.m.state(), State::kPoseEstimation);
    d.in.hands[1].p_base = p + Eigen::Vector3d(0.0, 0.2, 0.0);  // it went dark, the neighbour lit
    for (int i = 0; i < 500 && d.m.state() == State::kPoseEstimation; ++i) d.tick();
    EXPECT_EQ(d.m.state(), State::kReturn);
    EXPECT_EQ(d.last_transition.reason, Reason::kValveSwitchedOff);
    ASSERT_TRUE(d.until(State::kWait));
    EXPECT_TRUE(d.last_result.success);
  }
}

TEST(Machine, ApproachServoMovesTheLinesEndSidewaysOnlyAndWithinItsBound) {
  Driver d;
  d.run_to(State::kApproach);
  d.reach_after = 1000000;  // the line never ends: watch its target
  const Eigen::Vector3d end0 = d.out.arm.target.translation();
  const Eigen::Vector3d p0(0.8, 0.3, 0.1);  // where hand_sees() put the valve
  // The camera now sees the centre 4 mm to the side and 6 mm deeper (n = -x): only the side counts.
  d.hand_sees(Side::kLeft, true, p0 + Eigen::Vector3d(0.006, 0.004, 0.0));
  d.tick(60);
  ASSERT_EQ(d.m.state(), State::kApproach);
  Eigen::Vector3d shift = d.out.arm.target.translation() - end0;
  EXPECT_NEAR(shift.y(), 0.004, 2e-4);
  EXPECT_NEAR(shift.x(), 0.0, 1e-12);
  EXPECT_NEAR(shift.z(), 0.0, 1e-12);
  // A view 5 cm off moves the end by no more than the configured bound.
  d.hand_sees(Side::kLeft, true, p0 + Eigen::Vector3d(0.0, 0.0, 0.05));
  d.tick(60);
  shift = d.out.arm.target.translation() - end0;
  EXPECT_LE(shift.norm(), d.m.params().approach_servo_max_m + 1e-12);
  EXPECT_GT(shift.z(), 0.005);
  // Views without the valve leave the correction where it is.
  const Eigen::Vector3d held = d.out.arm.target.translation();
  d.hand_sees_nothing(Side::kLeft);
  d.tick(10);
  EXPECT_LT((d.out.arm.target.translation() - held).norm(), 1e-12);
}

TEST(Machine, LedsLostCloseUpOnTheLineDoNotAbort) {
  Driver d;
  d.run_to(State::kAlignment);
  ASSERT_TRUE(d.until(State::kApproach));
  d.reach_after = 200;
  d.hand_sees_nothing(Side::kLeft);  // the wheel fills the view
  d.tick(100);
  EXPECT_EQ(d.m.state(), State::kApproach);
  d.reach_after = 3;
  EXPECT_TRUE(d.until(State::kTurn));
}

TEST(Machine, APauseMidTurnResumesWithWhatIsLeftOfTheTurn) {
  // Paused with the last joint 0.6 rad into the turn: the resumed turn is the rest of it, not the
  // whole turn again from there (that turned a 90 deg job 110 deg). A stale-data hold (in a step
  // that turns the wrist) is the same re-issue.
  Driver d;
  d.run_to(State::kTurn);
  d.reach_after = 1000;  // the turn goes on until paused
  ASSERT_EQ(d.out.arm.mode, ArmMode::kTurn);
  const double whole = d.out.arm.turn_rad;
  ASSERT_GT(std::abs(whole), 1.0);
  const double sign = whole > 0.0 ? 1.0 : -1.0;
  const double q7 = d.in.arms[0].q[6];
  d.in.arms[0].q[6] = q7 - sign * 0.6;  // the joint's own sense of the turn does not matter
  d.tick();
  d.command(CommandKind::kPause);
  d.tick();
  ASSERT_EQ(d.m.state(), State::kPaused);
  d.in.arms[0].q[6] = q7 - sign * 0.65;  // braking to rest
  d.tick(5);
  d.command(CommandKind::kResume);
  d.tick();
  ASSERT_EQ(d.m.state(), State::kTurn);
  ASSERT_EQ(d.out.arm.mode, ArmMode::kTurn);
  EXPECT_NEAR(d.out.arm.turn_rad, whole - sign * 0.65, 1e-9);
  // Paused again at once, resumed: nothing more has turned, so the same remainder.
  d.command(CommandKind::kPause);
  d.tick();
  d.command(CommandKind::kResume);
  d.tick();
  EXPECT_NEAR(d.out.arm.turn_rad, whole - sign * 0.65, 1e-9);
}
