// Steps 1 and 2 (fsm/src/steps/search_steps.cpp): the head sweep, the arm search, and an arm that
// cannot reach its looking pose.
#include <algorithm>
#include <cmath>
#include <vector>

#include "fsm/alignment.hpp"
#include "machine_driver.hpp"

using namespace machine_test;
using kinematics::Pose;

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

// The head's fix on a wheel at bearing theta, `out` from the base z axis at height z.
void head_fixes(Driver& d, double theta, double out, double z) {
  d.in.head.has_position = true;
  d.in.head.p_base = Eigen::Vector3d(out * std::cos(theta), out * std::sin(theta), z);
}

TEST(Machine, ThePapersLookingPoseStandsWhereItSeesTheHeadsFixNearItsAxis) {
  // A wheel where the paper's panels put them: p_l as the paper gives it.
  fsm::MachineParams p = Driver::params();
  p.looking_radius_m = 0.65;
  p.looking_height_m = 0.45;
  p.looking_pitch_rad = 0.9;
  p.looking_distance_m = 0.39;
  Driver d(p);
  d.target(1, 1);
  d.tick();
  d.head_sees(1, true, 0.5);
  head_fixes(d, 0.5, 0.65 + 0.39 * std::cos(0.9), 0.45 - 0.39 * std::sin(0.9));
  ASSERT_TRUE(d.until(State::kArmSearch));
  const Pose paper = fsm::looking_pose(0.5, 0.65, 0.45, 0.9);
  EXPECT_TRUE(d.m.looking_pose().isApprox(paper, 1e-12));
  EXPECT_TRUE(d.out.arm.target.isApprox(paper, 1e-12));
}

TEST(Machine, ANearHighOrLowWheelIsLookedAtFromTheLookingDistance) {
  fsm::MachineParams p = Driver::params();
  p.looking_radius_m = 0.65;
  p.looking_height_m = 0.45;
  p.looking_pitch_rad = 0.9;
  p.looking_distance_m = 0.39;
  struct Case {
    double out, z;
  };
  // 0.62 m out: p_l would stand 3 cm from the wheel, its fingers in it. 0.55 m up: level with the
  // camera, 0.9 rad off its axis. -0.3 m: below it.
  for (const Case k : {Case{0.62, 0.15}, Case{0.80, 0.55}, Case{0.80, -0.30}}) {
    Driver d(p);
    d.target(1, 1);
    d.tick();
    d.head_sees(1, true, -0.3);
    head_fixes(d, -0.3, k.out, k.z);
    ASSERT_TRUE(d.until(State::kArmSearch));
    const Pose& look = d.m.looking_pose();
    const Eigen::Vector3d fix = d.in.head.p_base;
    const Eigen::Vector3d to_fix = fix - look.translation();
    // On the camera's view axis, far enough to see the wheel whole, no farther out than r, and at
    // a height Baxter's wrist holds.
    EXPECT_LT(std::acos(to_fix.normalized().dot(look.linear().col(2))), 1e-6) << k.out << " " << k.z;
    EXPECT_GE(to_fix.norm(), 0.6 * p.looking_distance_m) << k.out << " " << k.z;
    EXPECT_LE(std::hypot(look.translation().x(), look.translation().y()), p.looking_radius_m + 1e-12);
    EXPECT_GE(look.translation().z(), p.looking_height_m - p.looking_height_range_m - 1e-12);
    EXPECT_LE(look.translation().z(), p.looking_height_m + p.looking_height_range_m + 1e-12);
    EXPECT_TRUE(d.out.arm.target.isApprox(look, 1e-12));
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
  EXPECT_EQ(d.last_transition.reason, Reason::kNothingSeenAtLookingPose);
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
  EXPECT_EQ(d.last_transition.reason, Reason::kNothingSeenAtLookingPose);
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
  EXPECT_EQ(d.last_result.reason, Reason::kSearchAttemptsExhausted);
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
  EXPECT_EQ(d.last_transition.reason, Reason::kNoArmReachesLookingPose);
  d.unreachable = false;
  ASSERT_TRUE(d.until(State::kIdle));
  EXPECT_FALSE(d.last_result.success);
  EXPECT_EQ(d.last_result.reason, Reason::kNoArmReachesLookingPose);
}

TEST(Machine, ASetTheHeadTurnsAfterButNeverBringsIntoTheRoiEndsAsNotFoundInTheSweepsTime) {
  // A lit set the head sees outside R at a fixed bearing, never inside it (half hidden at the
  // image's edge, say): the head turns towards it from either side and never reaches an end of its
  // range, so no sweep is ever full.
  Driver d;
  d.target(1, 1);
  d.tick();
  d.head_sees(1, false, 0.5);
  const fsm::MachineParams& p = d.m.params();
  const double bound =
      (p.not_found_sweeps + 1) * (p.head_sweep_max_rad - p.head_sweep_min_rad) / p.head_speed_rad_s;
  const double t0 = d.in.t;
  for (int i = 0; i < 5000 && d.m.state() == State::kHeadSearch; ++i) d.tick();
  const double t = d.in.t - t0;
  ASSERT_EQ(d.m.state(), State::kIdle);
  EXPECT_EQ(d.last_transition.reason, Reason::kNotFound);
  ASSERT_TRUE(d.last_result.happened);
  EXPECT_EQ(d.last_result.reason, Reason::kNotFound);
  EXPECT_NEAR(t, bound, 0.1);
}

TEST(Machine, ALitValveNotFoundInTwoFullHeadSweepsEndsTheJobAsNotFound) {
  Driver d;
  d.target(1, 1);
  d.tick();
  ASSERT_EQ(d.m.state(), State::kHeadSearch);
  d.head_sees(0, false, 0.0);  // lit, but nowhere the head camera sees it
  const fsm::MachineParams& p = d.m.params();
  // The ends of the pan range the head arrives at (within the sweep's 0.01 rad), in order, until
  // the job ends.
  std::vector<double> ends;
  for (int i = 0; i < 2000 && d.m.state() == State::kHeadSearch; ++i) {
    d.tick();
    for (const double end : {p.head_sweep_min_rad, p.head_sweep_max_rad}) {
      if (std::abs(d.in.head_angle - end) < 0.01 && (ends.empty() || ends.back() != end)) ends.push_back(end);
    }
  }
  ASSERT_EQ(d.m.state(), State::kIdle);
  EXPECT_EQ(d.last_transition.reason, Reason::kNotFound);
  ASSERT_TRUE(d.last_result.happened);
  EXPECT_FALSE(d.last_result.success);
  EXPECT_EQ(d.last_result.reason, Reason::kNotFound);
  EXPECT_EQ(d.last_result.job.valve.panel, 1);
  EXPECT_FALSE(d.m.has_job());
  // From the middle: out to one end (not a full sweep), then across the whole range twice.
  ASSERT_EQ(ends.size(), 3u);
  EXPECT_DOUBLE_EQ(ends[0], p.head_sweep_max_rad);
  EXPECT_DOUBLE_EQ(ends[1], p.head_sweep_min_rad);
  EXPECT_DOUBLE_EQ(ends[2], p.head_sweep_max_rad);
  EXPECT_STREQ(fsm::to_string(Reason::kNotFound), "not_found");
}

TEST(Machine, AValveFirstSeenOnTheSecondFullSweepIsStillFound) {
  Driver d;
  d.target(1, 1);
  d.tick();
  d.head_sees(0, false, 0.0);
  const fsm::MachineParams& p = d.m.params();
  // Out to the upper end, then the first full sweep down to the lower end.
  int ends = 0;
  double last = 0.0;
  for (int i = 0; i < 2000 && ends < 2; ++i) {
    d.tick();
    for (const double end : {p.head_sweep_min_rad, p.head_sweep_max_rad}) {
      if (std::abs(d.in.head_angle - end) < 0.01 && end != last) {
        ++ends;
        last = end;
      }
    }
  }
  ASSERT_EQ(ends, 2);
  ASSERT_EQ(d.m.state(), State::kHeadSearch);
  d.head_sees(1, true, 0.3);
  ASSERT_TRUE(d.until(State::kArmSearch, 50));
  EXPECT_EQ(d.last_transition.reason, Reason::kValveFoundInRoi);
  EXPECT_TRUE(d.m.has_job());
}

TEST(Machine, ANotFoundValveGivesWayToTheNextJob) {
  Driver d;
  d.in.command.kind = CommandKind::kTarget;
  d.in.command.id = ++d.command_id;
  d.in.command.job_count = 2;
  d.in.command.jobs[0].valve = {1, 1};
  d.in.command.jobs[1].valve = {2, 3};
  d.tick();
  d.head_sees(0, false, 0.0);
  ASSERT_TRUE(d.until(State::kHeadSearch));
  std::vector<fsm::JobResult> results;
  for (int i = 0; i < 2000 && results.empty(); ++i) {
    d.tick();
    if (d.out.job_result.happened) results.push_back(d.out.job_result);
  }
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].reason, Reason::kNotFound);
  EXPECT_EQ(results[0].job.valve.panel, 1);
  // The second job starts its own search, with its own two sweeps.
  EXPECT_EQ(d.m.state(), State::kHeadSearch);
  EXPECT_EQ(d.last_transition.reason, Reason::kNewJob);
  ASSERT_TRUE(d.m.has_job());
  EXPECT_EQ(d.m.job().valve.panel, 2);
  ASSERT_TRUE(d.until(State::kIdle, 2000));
  EXPECT_EQ(d.last_result.reason, Reason::kNotFound);
  EXPECT_EQ(d.last_result.job.valve.panel, 2);
}
