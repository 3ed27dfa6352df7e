// The operating procedure of sec. 4, fed synthetic inputs tick by tick: every transition, every
// timeout and the situations the paper leaves open (occlusion, a valve switched off, A1 broken,
// stale data, unreachable valves).
#include "fsm/machine.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

using fsm::ArmMode;
using fsm::CommandKind;
using fsm::Direction;
using fsm::Machine;
using fsm::Reason;
using fsm::State;
using kinematics::Side;

namespace {

constexpr double kDt = 0.02;

/// Drives a Machine with a stand-in for the control core: a motion is "reached" a few ticks after
/// it is requested unless the test says the arm cannot get there.
class Driver {
 public:
  explicit Driver(fsm::MachineParams p = params()) : m(p) { in.arms[0].valid = in.arms[1].valid = true; }

  static fsm::MachineParams params() {
    fsm::MachineParams p;
    p.samples_per_estimate = 10;
    p.t_wait_s = 2.0;
    p.occlusion_timeout_s = 1.0;
    p.switched_off_s = 0.5;
    p.step_timeout_s = 30.0;
    return p;
  }

  void tick(int n = 1) {
    for (int i = 0; i < n; ++i) {
      in.t += kDt;
      ++seq;
      for (auto& h : in.hands) {
        if (hands_live) h.seq = seq;
      }
      if (head_live) in.head.seq = seq;
      // Feedback about the request of the last tick, as the core gives it.
      in.motion.request_id = out.arm.id;
      if (out.arm.id != last_id) {
        last_id = out.arm.id;
        ticks_on_request = 0;
      }
      ++ticks_on_request;
      in.motion.reached = !unreachable && ticks_on_request > reach_after;
      in.motion.unreachable = unreachable && ticks_on_request > reach_after;
      m.step(in, out);
      if (out.transition.happened) last_transition = out.transition;
      if (out.job_result.happened) last_result = out.job_result;
      if (out.ack.happened) last_ack = out.ack;
      if (out.notice != Reason::kNone) last_notice = out.notice;
      in.command = {};
      in.head_angle = out.head.move ? out.head.target_rad : in.head_angle;
    }
  }

  /// Ticks until the machine is in `s` (or gives up).
  bool until(State s, int max_ticks = 5000) {
    for (int i = 0; i < max_ticks && m.state() != s; ++i) tick();
    return m.state() == s;
  }

  void command(CommandKind k) {
    in.command.kind = k;
    in.command.id = ++command_id;
  }
  void target(int panel, int valve, Direction d = Direction::kClockwise, double angle = 1.57) {
    in.command.kind = CommandKind::kTarget;
    in.command.id = ++command_id;
    in.command.job_count = 1;
    in.command.jobs[0].valve = {static_cast<std::uint8_t>(panel), static_cast<std::uint8_t>(valve)};
    in.command.jobs[0].direction = d;
    in.command.jobs[0].angle_rad = angle;
  }

  void head_sees(int sets, bool in_roi, double bearing) {
    in.head.fresh = true;
    in.head.lit_sets = sets;
    in.head.in_roi = in_roi;
    in.head.bearing_rad = bearing;
  }

  /// The hand camera of `side` sees the valve at p (base), centred when `centred`.
  void hand_sees(Side side, bool centred = true, Eigen::Vector3d p = {0.8, 0.3, 0.1}) {
    auto& h = in.hands[static_cast<int>(side)];
    h.fresh = true;
    h.lit_sets = 1;
    h.has_pose = true;
    h.p_base = p;
    h.n_base = Eigen::Vector3d(-1, 0, 0);
    h.led_base = Eigen::Vector3d(0, 0, 1);
    h.p_cam = centred ? Eigen::Vector3d(0.001, -0.001, 0.4) : Eigen::Vector3d(0.05, 0.0, 0.4);
  }
  void hand_sees_nothing(Side side) {
    auto& h = in.hands[static_cast<int>(side)];
    h.fresh = true;
    h.lit_sets = 0;
    h.has_pose = false;
  }

  /// Runs a job from a target command to the Wait state.
  void run_to(State s) {
    target(1, 2);
    ASSERT_TRUE(until(State::kHeadSearch));
    head_sees(1, true, 0.4);
    ASSERT_TRUE(until(State::kArmSearch));
    hand_sees(Side::kLeft);
    if (s == State::kArmSearch) return;
    ASSERT_TRUE(until(State::kZoom));
    if (s == State::kZoom) return;
    ASSERT_TRUE(until(State::kPoseEstimation));
    if (s == State::kPoseEstimation) return;
    ASSERT_TRUE(until(State::kAlignment));
    if (s == State::kAlignment) return;
    ASSERT_TRUE(until(State::kApproach));
    if (s == State::kApproach) return;
    ASSERT_TRUE(until(State::kTurn));
    if (s == State::kTurn) return;
    ASSERT_TRUE(until(State::kWait));
  }

  /// A job on panel 1's valve 1 that the head camera finds and neither hand camera sees yet.
  void head_finds_valve_hands_see_nothing() {
    target(1, 1);
    tick();
    head_sees(1, true, 0.3);
    hand_sees_nothing(Side::kLeft);
    hand_sees_nothing(Side::kRight);
  }

  /// Runs a job into step 3 until it asks whether its arm can make steps 5-6 (no answer yet).
  bool zoom_until_reach_asked() {
    run_to(State::kZoom);
    reach_after = 1000000;
    for (int i = 0; i < 100 && !out.reach.ask; ++i) tick();
    return out.reach.ask;
  }

  /// A clockwise turn of `angle` on panel 2's valve 4 (the right arm), run to step 6's retract.
  bool right_arm_turns_to_retract(double angle) {
    if (!right_arm_sees(angle)) return false;
    led_before_turn = in.hands[1].led_base;
    return until(State::kRetract);
  }
  /// A job for right/d (the right arm's side): the head finds it, the right hand camera sees it.
  bool right_arm_sees(double angle = 1.57) {
    target(2, 4, Direction::kClockwise, angle);
    tick();
    head_sees(1, true, -0.4);
    if (!until(State::kArmSearch)) return false;
    hand_sees(Side::kRight);
    return true;
  }
  /// The right hand camera's LED direction once the wheel went `turned` clockwise: as seen from
  /// the robot, negative about the normal (which points at the camera).
  Eigen::Vector3d led_turned_cw(double turned) const {
    return Eigen::AngleAxisd(-turned, in.hands[1].n_base) * led_before_turn;
  }

  /// Runs a job into step 5 until the arm is sent to the standoff pose (after any planned move).
  bool to_standoff() {
    run_to(State::kAlignment);
    for (int i = 0; i < 500 && m.state() == State::kAlignment && out.arm.mode != ArmMode::kPose; ++i) tick();
    return m.state() == State::kAlignment && out.arm.mode == ArmMode::kPose;
  }

  Machine m;
  fsm::Inputs in;
  fsm::Outputs out;
  fsm::Transition last_transition;
  fsm::JobResult last_result;
  fsm::CommandAck last_ack;
  Reason last_notice = Reason::kNone;
  std::uint64_t seq = 0;
  std::uint32_t command_id = 0;
  std::uint32_t last_id = 0;
  int ticks_on_request = 0;
  int reach_after = 3;
  bool unreachable = false;
  bool hands_live = true;
  bool head_live = true;
  Eigen::Vector3d led_before_turn = Eigen::Vector3d::UnitZ();
};

}  // namespace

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

TEST(Machine, HeadSweepsBackAndForthUntilSomethingIsLit) {
  Driver d;
  d.target(1, 1);
  d.tick();
  d.head_sees(0, false, 0.0);
  double min_seen = 0.0, max_seen = 0.0;
  for (int i = 0; i < 200; ++i) {
    d.tick();
    ASSERT_TRUE(d.out.head.move);
    min_seen = std::min(min_seen, d.out.head.target_rad);
    max_seen = std::max(max_seen, d.out.head.target_rad);
  }
  EXPECT_DOUBLE_EQ(max_seen, d.m.params().head_sweep_max_rad);
  EXPECT_DOUBLE_EQ(min_seen, d.m.params().head_sweep_min_rad);
  EXPECT_EQ(d.m.state(), State::kHeadSearch);
}

TEST(Machine, LitSetOutsideTheRoiDoesNotStopTheSweep) {
  Driver d;
  d.target(1, 1);
  d.tick();
  d.head_sees(1, false, 0.3);
  d.tick(100);
  EXPECT_EQ(d.m.state(), State::kHeadSearch);
}

TEST(Machine, ASetSeenOutsideTheRoiTurnsTheHeadTowardsItNotTheWayTheSweepWent) {
  // After a job on the left panel the head faced left; the sweep went on left first and took 6 s
  // to come back to the right panel's valve, already at the image's edge.
  const fsm::MachineParams p = Driver::params();
  for (const double bearing : {-0.4, 0.4, p.head_sweep_min_rad - 0.2}) {
    Driver d;
    d.target(1, 1);
    d.tick();
    d.in.head_angle = 0.1;
    d.head_sees(1, false, bearing);
    d.tick();
    ASSERT_EQ(d.m.state(), State::kHeadSearch);
    ASSERT_TRUE(d.out.head.move);
    // Beyond the sweep's range the head could not bring it into R: the sweep goes on as it was.
    const bool reachable = bearing > p.head_sweep_min_rad;
    const double expected = reachable && bearing < 0.1 ? p.head_sweep_min_rad : p.head_sweep_max_rad;
    EXPECT_DOUBLE_EQ(d.out.head.target_rad, expected) << bearing;
  }
}

TEST(Machine, ValveInRoiSavesThetaAndPicksTheArmBySign) {
  for (double theta : {0.45, -0.45, 0.0}) {
    Driver d;
    d.target(1, 1);
    d.tick();
    d.head_sees(1, true, theta);
    ASSERT_TRUE(d.until(State::kArmSearch));
    EXPECT_EQ(d.last_transition.reason, Reason::kValveFoundInRoi);
    EXPECT_DOUBLE_EQ(d.m.theta(), theta);
    EXPECT_EQ(d.m.active_arm(), theta >= 0.0 ? Side::kLeft : Side::kRight);
    // Looking position p_l = [r cos(theta), r sin(theta), z_l], camera aligned with y-z.
    EXPECT_EQ(d.out.arm.mode, ArmMode::kPose);
    EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kCamera);
    const auto& p = d.m.params();
    EXPECT_NEAR(d.out.arm.target.translation().x(), p.looking_radius_m * std::cos(theta), 1e-12);
    EXPECT_NEAR(d.out.arm.target.translation().y(), p.looking_radius_m * std::sin(theta), 1e-12);
    EXPECT_NEAR(d.out.arm.target.translation().z(), p.looking_height_m, 1e-12);
    const Eigen::Vector3d view(std::cos(theta), std::sin(theta), 0.0);
    EXPECT_NEAR((d.out.arm.target.linear().col(2) - view).norm(), 0.0, 1e-12);
    EXPECT_NEAR(d.out.arm.target.linear().col(1).z(), -1.0, 1e-12);  // image down is down
  }
}

TEST(Machine, SecondLitValveBreaksA1AndTheMachineRefusesToGuess) {
  Driver d;
  d.target(1, 1);
  d.tick();
  d.head_sees(2, true, 0.2);
  d.tick(100);
  EXPECT_EQ(d.m.state(), State::kHeadSearch);
  EXPECT_TRUE(d.m.multiple_lit_valves());
  EXPECT_EQ(d.last_notice, Reason::kMultipleLitValves);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kHold);
  EXPECT_EQ(d.out.head.speed_rad_s, 0.0);  // the head holds too
  // Once only one is lit the procedure goes on.
  d.head_sees(1, true, 0.2);
  EXPECT_TRUE(d.until(State::kArmSearch, 10));
  EXPECT_FALSE(d.m.multiple_lit_valves());
}

TEST(Machine, ArmSearchFromAfarFirstComesStraightInToTheLookingRadiusKeepingItsOrientation) {
  Driver d;
  // The arm at rest out beside a panel: camera 1.05 m out, looking down.
  kinematics::Pose rest = kinematics::Pose::Identity();
  rest.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  rest.translation() << 0.2, 1.03, 0.2;
  d.in.arms[0].camera = rest;
  d.target(1, 2);
  ASSERT_TRUE(d.until(State::kHeadSearch));
  d.head_sees(1, true, 0.4);
  ASSERT_TRUE(d.until(State::kArmSearch));
  d.hand_sees_nothing(Side::kLeft);  // fresh frames, nothing in them yet
  d.tick();
  const fsm::MachineParams& p = d.m.params();
  EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kCamera);
  const Eigen::Vector3d c = d.out.arm.target.translation();
  EXPECT_NEAR(std::hypot(c.x(), c.y()), p.looking_radius_m, 1e-9);
  EXPECT_NEAR(c.z(), p.looking_height_m, 1e-9);
  EXPECT_NEAR(std::atan2(c.y(), c.x()), std::atan2(1.03, 0.2), 1e-9);  // along its own bearing
  EXPECT_LT((d.out.arm.target.linear() - rest.linear()).norm(), 1e-9);
  // Once in, the looking pose itself.
  const std::uint32_t first = d.out.arm.id;
  for (int i = 0; i < 50 && d.out.arm.id == first; ++i) d.tick();
  ASSERT_NE(d.out.arm.id, first);
  const kinematics::Pose looking =
      fsm::looking_pose(d.m.theta(), p.looking_radius_m, p.looking_height_m, p.looking_pitch_rad);
  EXPECT_LT((d.out.arm.target.translation() - looking.translation()).norm(), 1e-9);
  EXPECT_LT((d.out.arm.target.linear() - looking.linear()).norm(), 1e-9);
}

TEST(Machine, ArmSearchFromNearGoesStraightToTheLookingPose) {
  Driver d;
  d.in.arms[0].camera.translation() << 0.5, 0.3, 0.3;  // within r + retreat_beyond_m
  d.target(1, 2);
  ASSERT_TRUE(d.until(State::kHeadSearch));
  d.head_sees(1, true, 0.4);
  ASSERT_TRUE(d.until(State::kArmSearch));
  d.hand_sees_nothing(Side::kLeft);
  d.tick();
  const fsm::MachineParams& p = d.m.params();
  const kinematics::Pose looking =
      fsm::looking_pose(d.m.theta(), p.looking_radius_m, p.looking_height_m, p.looking_pitch_rad);
  EXPECT_LT((d.out.arm.target.translation() - looking.translation()).norm(), 1e-9);
}

TEST(Machine, ZoomLosingTheWheelOnceLooksAgainAndEstimatesFromThereIfNearEnough) {
  Driver d;
  d.run_to(State::kZoom);
  d.hand_sees_nothing(Side::kLeft);
  ASSERT_TRUE(d.until(State::kArmSearch));
  EXPECT_EQ(d.last_transition.reason, Reason::kLedsLost);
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
  EXPECT_EQ(d.last_transition.reason, Reason::kLedsLost);
}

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

TEST(Machine, AtTheStandoffALastJointWithoutRoomForTheTurnTakesAnotherGripByThatJointAlone) {
  // The plan judged the room on its IK posture; the servo may hold the pose with the last joint
  // elsewhere. Here it stands 0.5 rad from its upper stop and the clockwise turn needs ~1.9 rad.
  Driver d;
  ASSERT_TRUE(d.to_standoff());
  const Eigen::Matrix3d first = d.out.arm.target.linear();
  d.in.arms[0].gripper.linear() = first;
  d.in.arms[0].q[6] = d.m.params().wrist_upper_rad[0] - 0.5;
  for (int i = 0; i < 500 && d.m.state() == State::kAlignment && d.out.arm.mode != ArmMode::kTurn; ++i)
    d.tick();
  ASSERT_EQ(d.m.state(), State::kAlignment);
  ASSERT_EQ(d.out.arm.mode, ArmMode::kTurn);
  // Whole spoke gaps, away from the upper stop, far enough that the turn then fits.
  const fsm::MachineParams& p = d.m.params();
  const double step = 2.0 * M_PI / p.spoke_count;
  const double roll = d.out.arm.turn_rad;
  EXPECT_NEAR(std::remainder(roll, step), 0.0, 1e-6);
  const double q_at = d.in.arms[0].q[6] + p.wrist_axis_sign[0] * roll;
  EXPECT_LE(q_at + p.wrist_axis_sign[0] * (1.57 + p.turn_play_rad + p.max_turn_extra_rad),
            p.wrist_upper_rad[0]);
  EXPECT_GE(q_at, p.wrist_lower_rad[0]);
  d.in.arms[0].q[6] = q_at;
  ASSERT_TRUE(d.until(State::kApproach, 500));
  const Eigen::Matrix3d next = d.out.arm.target.linear();
  EXPECT_LT((next.col(2) - first.col(2)).norm(), 1e-9);  // the same axis into the wheel
  // The new grip is the old one rolled by the joint's turn about that axis.
  const Eigen::Matrix3d rolled = Eigen::AngleAxisd(roll, first.col(2)).toRotationMatrix() * first;
  EXPECT_LT((next - rolled).norm(), 1e-6);
}

TEST(Machine, AtTheStandoffALastJointWithRoomKeepsItsGrip) {
  Driver d;
  ASSERT_TRUE(d.to_standoff());
  const Eigen::Matrix3d first = d.out.arm.target.linear();
  d.in.arms[0].gripper.linear() = first;
  d.in.arms[0].q[6] = 0.0;
  bool turned = false;
  for (int i = 0; i < 500 && d.m.state() == State::kAlignment; ++i) {
    d.tick();
    turned = turned || d.out.arm.mode == ArmMode::kTurn;
  }
  EXPECT_FALSE(turned);
  ASSERT_EQ(d.m.state(), State::kApproach);
  EXPECT_LT((d.out.arm.target.linear() - first).norm(), 1e-9);
}

namespace {

/// Runs a job to the standoff, where the hand then sees the normal `seen` (and its mirror
/// `mirror`), and returns the line's end pose.
kinematics::Pose line_end_after_standoff_sees(const Eigen::Vector3d& seen, const Eigen::Vector3d& mirror) {
  Driver d;
  EXPECT_TRUE(d.to_standoff());
  d.in.hands[0].n_base = seen;
  d.in.hands[0].n_mirror_base = mirror;
  EXPECT_TRUE(d.until(State::kApproach, 500));
  EXPECT_EQ(d.out.arm.mode, ArmMode::kLine);
  return d.out.arm.target;
}

Eigen::Vector3d about_z(double deg) {
  return Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(-1, 0, 0);
}

}  // namespace

TEST(Machine, AtTheStandoffTheNormalSeenThereSetsTheLine) {
  // Step 4 saw the normal (-1, 0, 0); the closer look at the standoff sees it 4 deg off.
  const Eigen::Vector3d n = about_z(4.0);
  const kinematics::Pose end = line_end_after_standoff_sees(n, about_z(-25.0));
  const fsm::MachineParams p = Driver::params();
  const Eigen::Vector3d valve(0.8, 0.3, 0.1);
  EXPECT_LT((end.linear().col(2) + n).norm(), 1e-6);  // the gripper axis into the wheel
  EXPECT_LT((end.translation() - (valve - (p.insertion_depth_m - p.approach_margin_m) * n)).norm(), 1e-6);
}

TEST(Machine, AtTheStandoffANormalFarFromStepFoursIsNotAveragedIn) {
  // 12 deg off: beyond the gate, the planar ambiguity's other branch rather than a better look.
  const kinematics::Pose end = line_end_after_standoff_sees(about_z(12.0), about_z(-30.0));
  EXPECT_LT((end.linear().col(2) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-6);
}

TEST(Machine, AReturnWhoseLookingPoseIsOutOfReachEndsTheTurnedJobWhereTheArmStands) {
  // Step 2 may find the LEDs before its looking pose: the pose may never be reachable.
  Driver d;
  d.run_to(State::kTurn);
  ASSERT_TRUE(d.until(State::kReturn));
  for (int i = 0;
       i < 200 && !(d.out.arm.mode == ArmMode::kPose && d.out.arm.frame == kinematics::ToolFrame::kCamera);
       ++i) {
    d.tick();
  }
  ASSERT_EQ(d.out.arm.mode, ArmMode::kPose);
  EXPECT_TRUE(d.out.arm.plan);  // found by IK, not left to the servo's own way
  d.unreachable = true;
  ASSERT_TRUE(d.until(State::kWait, 50));
  EXPECT_TRUE(d.last_result.happened);
  EXPECT_TRUE(d.last_result.success);
}

TEST(Machine, ArmSearchFindsTheLedsAndZooms) {
  Driver d;
  d.run_to(State::kZoom);
  EXPECT_EQ(d.last_transition.reason, Reason::kLedsFound);
  EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kCamera);
  // Zoom target: the camera at distance d from the valve, between the line of sight it was seen
  // along (the camera sits at the base origin here) and the wheel's normal, looking at the centre.
  const Eigen::Vector3d valve(0.8, 0.3, 0.1);
  const Eigen::Vector3d sight = (Eigen::Vector3d::Zero() - valve).normalized();
  const double w = d.m.params().zoom_frontal_weight;
  const Eigen::Vector3d u = (w * Eigen::Vector3d(-1, 0, 0) + (1 - w) * sight).normalized();
  // First out to d + zoom_via_m on that axis (the hand turns away from any neighbouring wheel)...
  const double far = d.m.params().zoom_distance_m + d.m.params().zoom_via_m;
  EXPECT_LT((d.out.arm.target.translation() - (valve + far * u)).norm(), 1e-9);
  EXPECT_LT((d.out.arm.target.linear().col(2) + u).norm(), 1e-9);
  // ... then, once there, straight in along it to d: a new motion.
  const std::uint32_t first = d.out.arm.id;
  for (int i = 0; i < 50 && d.out.arm.id == first; ++i) d.tick();
  ASSERT_NE(d.out.arm.id, first);
  EXPECT_EQ(d.m.state(), State::kZoom);
  const Eigen::Vector3d expected = valve + d.m.params().zoom_distance_m * u;
  EXPECT_LT((d.out.arm.target.translation() - expected).norm(), 1e-9);
  EXPECT_LT((d.out.arm.target.linear().col(2) + u).norm(), 1e-9);
}

TEST(Machine, ZoomWithoutAViaGoesStraightToItsDistance) {
  fsm::MachineParams p = Driver::params();
  p.zoom_via_m = 0.0;
  Driver d(p);
  d.run_to(State::kZoom);
  const Eigen::Vector3d valve(0.8, 0.3, 0.1);
  EXPECT_NEAR((d.out.arm.target.translation() - valve).norm(), p.zoom_distance_m, 1e-9);
}

TEST(Machine, OcclusionInArmSearchBeyondTheTimeoutReturnsToHeadSearch) {
  Driver d;
  d.target(1, 1);
  d.tick();
  d.head_sees(1, true, 0.3);
  ASSERT_TRUE(d.until(State::kArmSearch));
  d.head_sees(0, false, 0.0);
  d.hand_sees_nothing(Side::kLeft);
  const double t0 = d.in.t;
  ASSERT_TRUE(d.until(State::kHeadSearch));
  EXPECT_EQ(d.last_transition.reason, Reason::kLedsLost);
  EXPECT_GE(d.in.t - t0, d.m.params().occlusion_timeout_s);
  EXPECT_LT(d.in.t - t0, d.m.params().occlusion_timeout_s + 0.5);
  EXPECT_TRUE(d.m.has_job());  // the job is still wanted
}

TEST(Machine, NothingSeenFromTheLookingPoseLooksAgainFromBesideItThenGivesUp) {
  fsm::MachineParams p = Driver::params();
  p.search_shift_s = 0.3;  // shorter than the occlusion timeout: the shifts come first
  Driver d(p);
  d.target(1, 1);
  d.tick();
  d.head_sees(1, true, 0.3);
  ASSERT_TRUE(d.until(State::kArmSearch));
  d.head_sees(0, false, 0.0);
  d.hand_sees_nothing(Side::kLeft);
  d.tick(5);
  const Eigen::Vector3d looking = d.out.arm.target.translation();
  std::vector<Eigen::Vector3d> seen_from{looking};
  for (int i = 0; i < 400 && d.m.state() == State::kArmSearch; ++i) {
    d.tick();
    const Eigen::Vector3d at = d.out.arm.target.translation();
    if ((at - seen_from.back()).norm() > 1e-9 && d.m.state() == State::kArmSearch) seen_from.push_back(at);
  }
  // Four other viewpoints, each search_shift_m or three quarters of it from the looking pose.
  ASSERT_EQ(seen_from.size(), 5u);
  for (std::size_t k = 1; k < seen_from.size(); ++k) {
    const double off = (seen_from[k] - looking).norm();
    EXPECT_GE(off, 0.75 * p.search_shift_m - 1e-9);
    EXPECT_LE(off, p.search_shift_m + 1e-9);
  }
  EXPECT_EQ(d.m.state(), State::kHeadSearch);
  EXPECT_EQ(d.last_transition.reason, Reason::kLedsLost);
}

TEST(Machine, RepeatedSearchFailuresFailTheJob) {
  Driver d;
  d.target(1, 1);
  d.tick();
  for (int attempt = 0; attempt < d.m.params().max_search_attempts; ++attempt) {
    d.head_sees(1, true, 0.3);
    ASSERT_TRUE(d.until(State::kArmSearch));
    d.head_sees(0, false, 0.0);
    d.hand_sees_nothing(Side::kLeft);
    ASSERT_TRUE(
        d.until(attempt + 1 < d.m.params().max_search_attempts ? State::kHeadSearch : State::kAborting));
  }
  ASSERT_TRUE(d.until(State::kIdle));
  EXPECT_TRUE(d.last_result.happened);
  EXPECT_FALSE(d.last_result.success);
  EXPECT_EQ(d.last_result.reason, Reason::kLedsLost);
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

TEST(Machine, FullJobTurnsInTheCommandedDirectionAndReturns) {
  for (Direction dir : {Direction::kClockwise, Direction::kCounterClockwise}) {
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
    EXPECT_DOUBLE_EQ(d.out.arm.turn_rad, dir == Direction::kClockwise ? turn : -turn);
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

TEST(Machine, AReturnNearTheOtherArmBacksOutNoFurtherAndRetracesStep5ByTheServo) {
  // An arm working across: backing out along the wheel's axis brings its wrist towards the other
  // arm's shoulder, and the joint-space way back passes it (left/a by the right arm, 9 of 200
  // trials stopped there). The back-off ends where it closes on that arm; the servo retraces
  // step 5's way.
  Driver d;
  ASSERT_TRUE(d.right_arm_sees());
  kinematics::Pose aligned_from = kinematics::Pose::Identity();
  aligned_from.translation() = Eigen::Vector3d(0.5, -0.2, 0.3);
  aligned_from.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()).toRotationMatrix();
  d.in.arms[1].gripper = aligned_from;  // where the gripper is when step 5 begins
  ASSERT_TRUE(d.until(State::kAlignment));
  d.in.arms[1].gripper = kinematics::Pose::Identity();
  ASSERT_LT(0.2, d.m.params().arm_near_m);
  d.in.arms_apart_m = 0.2;
  ASSERT_TRUE(d.until(State::kReturn));
  ASSERT_EQ(d.out.arm.mode, ArmMode::kLine);
  d.reach_after = 1000000;  // the back-off would go on
  d.tick(5);
  ASSERT_EQ(d.out.arm.mode, ArmMode::kLine);
  d.in.arms_apart_m = 0.197;  // within the reading's noise
  d.tick(5);
  ASSERT_EQ(d.out.arm.mode, ArmMode::kLine);
  d.in.arms_apart_m = 0.19;  // closing
  d.tick();
  EXPECT_EQ(d.out.arm.mode, ArmMode::kJoint);
  d.unreachable = true;  // refused: its path passes the other arm
  d.reach_after = 1;
  for (int i = 0; i < 10 && d.out.arm.mode == ArmMode::kJoint; ++i) d.tick();
  ASSERT_EQ(d.out.arm.mode, ArmMode::kPose);
  EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kGripper);
  EXPECT_FALSE(d.out.arm.plan);
  EXPECT_TRUE(d.out.arm.target.isApprox(aligned_from));
  d.unreachable = false;
  for (int i = 0; i < 10 && d.out.arm.frame == kinematics::ToolFrame::kGripper; ++i) d.tick();
  EXPECT_EQ(d.out.arm.mode, ArmMode::kLine);  // out along the view axis, as step 3 came in
  EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kCamera);
  for (int i = 0; i < 10 && d.out.arm.mode == ArmMode::kLine; ++i) d.tick();
  EXPECT_EQ(d.out.arm.mode, ArmMode::kPose);
  EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kCamera);
  EXPECT_TRUE(d.out.arm.plan);
  ASSERT_TRUE(d.until(State::kWait));
  EXPECT_TRUE(d.last_result.success);
}

TEST(Machine, TheWayBackRetracesAPlannedAlignmentsJointPartToWhereItBegan) {
  // Step 5's planned move backs out first and then goes in joint space from there: the return
  // goes back in joint space to that posture, not on a straight joint path to the zoom posture,
  // which can sweep a neighbouring wheel.
  Driver d;
  ASSERT_TRUE(d.right_arm_sees());
  d.in.arms[1].q.setConstant(0.1);  // the zoom posture
  ASSERT_TRUE(d.until(State::kAlignment));
  kinematics::JointVector joint_from = kinematics::JointVector::Constant(0.3);
  d.in.motion.joint_started = true;  // the core: the joint part began here, after its retreat
  d.in.motion.joint_from = joint_from;
  d.tick(2);
  d.in.motion.joint_started = false;
  d.in.arms[1].q.setZero();
  d.in.arms_apart_m = d.m.params().arm_near_m + 0.1;
  ASSERT_TRUE(d.until(State::kReturn));
  for (int i = 0; i < 200 && d.out.arm.mode == ArmMode::kLine; ++i) d.tick();
  ASSERT_EQ(d.out.arm.mode, ArmMode::kJoint);
  EXPECT_EQ(d.out.arm.joint_target, joint_from);
}

TEST(Machine, AWheelSeenShortFromTheStandoffIsGoneIntoAgainOnceForTheRest) {
  // Step 6c: most turns are not watched, and the fingers' free play spreads how far the wheel
  // goes (trial 134: 20.6 deg of play, the wheel 10 deg short). Back at the standoff the LEDs say.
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
  d.target(2, 4, Direction::kClockwise, angle);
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
  // (schedule seed 21: left/d lit beside left/b, and a make-up went in for left/b on left/d's
  // LEDs). Another wheel's LEDs say nothing of this one's turn; this one gone dark is done.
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
  EXPECT_EQ(d.last_transition.reason, Reason::kZoomSettledOffCentre) << fsm::to_string(d.last_transition.reason);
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

TEST(Machine, AnArmSwappedInGoesToItsLookingPoseInJointSpace) {
  // The arm swapped in stands where its last job left it, often at a looking pose on its own
  // side: its servo's way across passed the wrist's singularity and stalled against s1 and e0
  // (schedule seeds 1 and 3, left/d by the right arm).
  Driver d;
  ASSERT_TRUE(d.zoom_until_reach_asked());
  d.in.reach = {true, Side::kLeft, false};
  d.tick();
  d.in.reach = {true, Side::kRight, true};
  d.hand_sees_nothing(Side::kRight);
  d.tick();
  d.in.reach = {};
  d.reach_after = 3;
  ASSERT_TRUE(d.until(State::kArmSearch, 500));
  ASSERT_EQ(d.m.active_arm(), Side::kRight);
  d.tick(2);
  EXPECT_EQ(d.out.arm.side, Side::kRight);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kPose);
  EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kCamera);
  EXPECT_TRUE(d.out.arm.plan);
  EXPECT_TRUE(d.out.arm.joint_space);
  // From the looking pose the zoom is the servo's again: a short move the camera watches.
  d.reach_after = 3;
  d.hand_sees(Side::kRight);
  ASSERT_TRUE(d.until(State::kZoom, 200));
  d.tick();
  EXPECT_FALSE(d.out.arm.joint_space);
}

namespace {

/// Step 3 of a job on the left, with the reach check answering: only the right arm can.
void swap_to_the_right_arm(Driver& d) {
  ASSERT_TRUE(d.zoom_until_reach_asked());
  d.in.reach = {true, Side::kLeft, false};
  d.tick();
  d.in.reach = {true, Side::kRight, true};
  d.tick();
  d.in.reach = {};
}

}  // namespace

TEST(Machine, BeforeAnArmWorksAcrossTheOtherBacksOutFoldsAndSwingsToItsParkPosture) {
  // The idle arm would stand in front of the panel the other reaches across to: the arms met in
  // every such trial (70 of 200) before it was parked.
  const fsm::MachineParams p = Driver::params();
  Driver d(p);
  d.in.arms[0].gripper.translation() << 0.5, 0.4, 0.3;  // its axis along base z
  d.in.arms[0].q << 0.3, -0.2, 0.5, 1.0, -0.4, 0.9, 0.1;
  swap_to_the_right_arm(d);
  ASSERT_EQ(d.m.state(), State::kPark);
  EXPECT_EQ(d.m.active_arm(), Side::kLeft);
  // Near the wheel: first straight back along its own axis,
  EXPECT_EQ(d.out.arm.side, Side::kLeft);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kLine);
  EXPECT_LT((d.out.arm.target.translation() - Eigen::Vector3d(0.5, 0.4, 0.3 - p.park_backoff_m)).norm(),
            1e-12);
  // as far as it goes: a limit that stops it (s1, from the zoom pose) ends it within a second.
  EXPECT_GT(d.out.arm.stall_s, 0.0);
  EXPECT_LE(d.out.arm.stall_s, 1.0);
  d.reach_after = 3;
  for (int i = 0; i < 50 && d.out.arm.mode == ArmMode::kLine; ++i) d.tick();
  // then folded where it stands, shoulder and elbow as parked (the hand comes back to the robot),
  ASSERT_EQ(d.out.arm.mode, ArmMode::kJoint);
  EXPECT_EQ(d.out.arm.stall_s, 0.0);
  EXPECT_EQ(d.out.arm.side, Side::kLeft);
  kinematics::JointVector folded = d.in.arms[0].q;
  folded[1] = p.park_q[0][1];
  folded[3] = p.park_q[0][3];
  EXPECT_TRUE(d.out.arm.joint_target.isApprox(folded));
  // then joint space to the park posture itself.
  const std::uint32_t fold = d.out.arm.id;
  for (int i = 0; i < 50 && d.out.arm.id == fold; ++i) d.tick();
  EXPECT_EQ(d.m.state(), State::kPark);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kJoint);
  EXPECT_EQ(d.out.arm.side, Side::kLeft);
  EXPECT_TRUE(d.out.arm.joint_target.isApprox(p.park_q[0]));
  // Only then does the other arm move, in joint space, across to its looking pose.
  for (int i = 0; i < 50 && d.m.state() == State::kPark; ++i) {
    d.tick();
    if (d.m.state() == State::kPark) {
      EXPECT_EQ(d.out.arm.side, Side::kLeft);
    }
  }
  ASSERT_EQ(d.m.state(), State::kArmSearch);
  EXPECT_EQ(d.last_transition.reason, Reason::kArmParked);
  EXPECT_EQ(d.out.arm.side, Side::kRight);
  EXPECT_TRUE(d.out.arm.joint_space);
}

TEST(Machine, AParkedArmRetracesStep5OnlyIfItLeftThePostureStep5BeganFrom) {
  // Step 5 found no posture for any grip (trial 139): the arm never left the posture it began
  // from. Parked, it backs out; going back to that posture then took the fingers onto the panel,
  // so it folds from there. An arm that did move retraces its way back first.
  for (const bool moved : {false, true}) {
    const fsm::MachineParams p = Driver::params();
    Driver d(p);
    const kinematics::JointVector began =
        (kinematics::JointVector() << 0.4, -0.3, 0.2, 1.1, -0.2, 0.8, 0.3).finished();
    d.in.arms[0].q = began;
    d.run_to(State::kAlignment);
    if (moved) d.in.arms[0].q[0] += 0.3;
    d.unreachable = true;  // no grip reaches the standoff: the other arm is asked, and can
    ASSERT_TRUE(d.until(State::kPark, 500)) << moved;
    ASSERT_EQ(d.out.arm.side, Side::kLeft);
    ASSERT_EQ(d.out.arm.mode, ArmMode::kLine) << moved;  // backing out, then
    d.unreachable = false;
    for (int i = 0; i < 50 && d.out.arm.mode == ArmMode::kLine; ++i) d.tick();
    ASSERT_EQ(d.out.arm.mode, ArmMode::kJoint) << moved;
    if (moved) {
      EXPECT_TRUE(d.out.arm.joint_target.isApprox(began));
    } else {
      EXPECT_DOUBLE_EQ(d.out.arm.joint_target[1], p.park_q[0][1]);  // the fold
      EXPECT_DOUBLE_EQ(d.out.arm.joint_target[3], p.park_q[0][3]);
    }
  }
}

TEST(Machine, AnArmThatCannotBeParkedFailsTheJobAndTheOtherNeverMoves) {
  Driver d;
  swap_to_the_right_arm(d);
  ASSERT_EQ(d.m.state(), State::kPark);
  d.reach_after = 3;
  d.unreachable = true;  // every phase stalls: the last leaves the arm short of its park posture
  for (int i = 0; i < 100 && d.m.state() == State::kPark; ++i) {
    d.tick();
    EXPECT_EQ(d.out.arm.side, Side::kLeft);
  }
  EXPECT_EQ(d.m.state(), State::kIdle);
  ASSERT_TRUE(d.last_result.happened);
  EXPECT_FALSE(d.last_result.success);
  EXPECT_EQ(d.last_result.reason, Reason::kParkUnreachable);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kHold);
}

TEST(Machine, AnArmThatWorkedAcrossIsParkedBeforeTheOtherWorksOnItsOwnSide) {
  Driver d;
  swap_to_the_right_arm(d);
  d.reach_after = 3;
  ASSERT_TRUE(d.until(State::kArmSearch, 500));
  d.hand_sees(Side::kRight);
  ASSERT_TRUE(d.until(State::kIdle, 20000));  // the right arm turned the left panel's valve
  ASSERT_TRUE(d.last_result.success);
  // Next valve on the left: the right arm still stands at that panel's looking pose.
  d.target(1, 3);
  ASSERT_TRUE(d.until(State::kHeadSearch));
  d.head_sees(1, true, 0.4);
  d.tick();
  ASSERT_EQ(d.m.state(), State::kPark);
  EXPECT_EQ(d.out.arm.side, Side::kRight);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kJoint);  // at a looking pose: no backing out, folded first
  ASSERT_TRUE(d.until(State::kArmSearch, 500));
  EXPECT_EQ(d.m.active_arm(), Side::kLeft);
  EXPECT_EQ(d.out.arm.side, Side::kLeft);
  ASSERT_TRUE(d.until(State::kIdle, 20000));
  // A valve on the right: each arm on its own side, nothing is in the way and nothing parks.
  d.target(2, 1);
  ASSERT_TRUE(d.until(State::kHeadSearch));
  d.head_sees(1, true, -0.4);
  d.hand_sees(Side::kRight);
  d.tick();
  EXPECT_EQ(d.m.state(), State::kArmSearch);
  EXPECT_EQ(d.m.active_arm(), Side::kRight);
}

TEST(Machine, AStalledLookingPoseIsRetriedOnceInJointSpaceBeforeTheOtherArm) {
  Driver d;
  d.head_finds_valve_hands_see_nothing();
  ASSERT_TRUE(d.until(State::kArmSearch));
  d.tick();
  EXPECT_FALSE(d.out.arm.plan);  // the servo's own way first
  d.unreachable = true;
  for (int i = 0; i < 50 && !d.out.arm.joint_space; ++i) d.tick();
  EXPECT_EQ(d.m.state(), State::kArmSearch);
  EXPECT_EQ(d.m.active_arm(), Side::kLeft);
  EXPECT_TRUE(d.out.arm.plan);
  EXPECT_TRUE(d.out.arm.joint_space);
  EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kCamera);
  // Stalled that way too: now the other arm, once this one is parked.
  ASSERT_TRUE(d.until(State::kPark, 50));
  EXPECT_EQ(d.last_transition.reason, Reason::kLookingPoseUnreachable);
  d.unreachable = false;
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
  // The demo's left/d: the left arm's posture at 0.015 of its range from a limit; its alignment
  // servoed 40 s and ended unreachable, where the right arm had room (0.19).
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

TEST(Machine, ValveLitOnTheSamePanelDuringWaitGoesStraightToArmSearch) {
  Driver d;
  d.run_to(State::kWait);
  d.hand_sees_nothing(Side::kLeft);
  d.tick(5);
  d.target(1, 3);
  d.tick(5);
  EXPECT_EQ(d.m.state(), State::kWait);
  d.hand_sees(Side::kLeft);
  ASSERT_TRUE(d.until(State::kArmSearch, 5));
  EXPECT_EQ(d.last_transition.reason, Reason::kValveOnSamePanel);
  EXPECT_EQ(d.m.job().valve.valve, 3);
}

TEST(Machine, AfterTWaitAPendingJobStartsAHeadSearch) {
  Driver d;
  d.run_to(State::kWait);
  d.hand_sees_nothing(Side::kLeft);
  d.target(2, 1);
  d.tick();
  ASSERT_TRUE(d.until(State::kHeadSearch));
  EXPECT_EQ(d.last_transition.reason, Reason::kNewJob);
}

TEST(Machine, ValveSwitchedOffOnTheWayInAbortsAndReturns) {
  Driver d;
  d.reach_after = 100;  // a slow alignment
  d.run_to(State::kAlignment);
  d.tick(5);
  d.hand_sees_nothing(Side::kLeft);
  const double t0 = d.in.t;
  // On the way (a joint-space move may turn the camera away) the dark view is not judged ...
  d.tick(80);
  EXPECT_EQ(d.m.state(), State::kAlignment);
  // ... at the standoff, facing the wheel, it is.
  ASSERT_TRUE(d.until(State::kAborting, 100));
  EXPECT_EQ(d.last_transition.reason, Reason::kValveSwitchedOff);
  EXPECT_GE(d.in.t - t0, 95 * 0.02);
  d.tick();
  EXPECT_EQ(d.out.arm.frame, kinematics::ToolFrame::kCamera);  // back to the looking pose
  d.reach_after = 3;
  ASSERT_TRUE(d.until(State::kIdle));
  EXPECT_FALSE(d.last_result.success);
  EXPECT_EQ(d.last_result.reason, Reason::kValveSwitchedOff);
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

TEST(Machine, UnreachableValveTriesTheOtherArmThenFails) {
  Driver d;
  d.head_finds_valve_hands_see_nothing();
  d.unreachable = true;
  ASSERT_TRUE(d.until(State::kArmSearch));
  EXPECT_EQ(d.m.active_arm(), Side::kLeft);
  ASSERT_TRUE(d.until(State::kPark, 50));
  EXPECT_EQ(d.last_transition.reason, Reason::kLookingPoseUnreachable);
  d.unreachable = false;  // the left arm parks
  ASSERT_TRUE(d.until(State::kArmSearch, 500));
  EXPECT_EQ(d.m.active_arm(), Side::kRight);
  EXPECT_EQ(d.out.arm.side, Side::kRight);
  d.unreachable = true;
  ASSERT_TRUE(d.until(State::kAborting, 50));
  EXPECT_EQ(d.last_transition.reason, Reason::kNoArmCanReach);
  d.unreachable = false;
  ASSERT_TRUE(d.until(State::kIdle));
  EXPECT_FALSE(d.last_result.success);
  EXPECT_EQ(d.last_result.reason, Reason::kNoArmCanReach);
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
  d.target(1, 1, Direction::kClockwise, -1.0);
  d.tick();
  EXPECT_STREQ(d.last_ack.why, "turn angle out of range");
  d.target(1, 1, Direction::kClockwise, std::nan(""));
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

TEST(Machine, AbortInsideTheWheelLeavesAlongTheLine) {
  Driver d;
  d.reach_after = 3;
  d.run_to(State::kTurn);
  d.reach_after = 100;
  d.tick(2);
  d.command(CommandKind::kAbort);
  d.tick();
  EXPECT_TRUE(d.last_ack.accepted);
  EXPECT_EQ(d.m.state(), State::kAborting);
  EXPECT_EQ(d.out.arm.mode, ArmMode::kLine);
  d.reach_after = 3;
  ASSERT_TRUE(d.until(State::kIdle));
  EXPECT_EQ(d.last_result.reason, Reason::kAbortCommand);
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
  EXPECT_EQ(d.last_transition.reason, Reason::kStepTimeout);
  EXPECT_NEAR(d.in.t - t0, d.m.params().step_timeout_s, 0.1);
}

TEST(Machine, EveryStateAndReasonPrintsAsAWord) {
  for (int s = 0; s < fsm::kStateCount; ++s) {
    EXPECT_STRNE(fsm::to_string(static_cast<State>(s)), "unknown");
  }
  EXPECT_STREQ(fsm::to_string(Reason::kMultipleLitValves), "multiple_lit_valves");
  EXPECT_EQ(fsm::paper_step(State::kZoom), 3);
  EXPECT_EQ(fsm::paper_step(State::kTurn), 6);
}
