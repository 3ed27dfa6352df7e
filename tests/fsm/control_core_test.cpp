// The control core: what it sends the arm is finite, inside the limits, ramped, never moved by
// stale data, and computed without a single heap allocation.
#include "fsm/control_core.hpp"

#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "core_model.hpp"
#include "kinematics/arm_clearance.hpp"
#include "kinematics/forward_kinematics.hpp"

namespace {

class CoreFixture : public ::testing::Test, protected testing_support::CoreModel {
 protected:
  CoreFixture() : core(left, right, head, params) {
    q[0] = neutral;
    q[1] = q[0];
    q[1][0] = -q[0][0];
  }

  /// One tick with a perfect robot that integrates the command.
  void tick() {
    in.t += params.control.period_s;
    in.robot.valid = true;
    in.robot.stamp_t = in.t;
    in.robot.q = q;
    core.tick(in, out);
    for (int s = 0; s < 2; ++s) q[s] += out.qdot[s] * params.control.period_s;
    in.command = {};
  }

  /// A hand observation of a valve `distance` in front of the left hand camera.
  fsm::CameraObservation valve_seen(double t, std::uint64_t seq) const {
    fsm::CameraObservation o;
    o.seq = seq;
    o.capture_t = t;
    o.frame_ok = true;
    o.lit_sets = 1;
    o.has_pose = true;
    o.p_cam = Eigen::Vector3d(0.01, -0.02, 0.35);
    o.n_cam = Eigen::Vector3d(0.1, 0.0, -1.0).normalized();
    o.led_cam = Eigen::Vector3d(1, 1, 0).normalized();
    return o;
  }

  /// The head camera's result: one lit set, `du_px` right of the image centre, in the ROI or not.
  fsm::CameraObservation head_sees(double t, std::uint64_t seq, double du_px, bool in_roi) const {
    fsm::CameraObservation o;
    o.seq = seq;
    o.capture_t = t;
    o.frame_ok = true;
    o.lit_sets = 1;
    o.in_roi = in_roi;
    o.centre_u_px = params.head_camera.cx + du_px;
    o.centre_v_px = params.head_camera.cy;
    return o;
  }

  void target(int panel, int valve) {
    in.command.kind = fsm::CommandKind::kTarget;
    in.command.id = 7;
    in.command.job_count = 1;
    in.command.jobs[0].valve = {static_cast<std::uint8_t>(panel), static_cast<std::uint8_t>(valve)};
    in.command.jobs[0].angle_rad = 1.5;
  }

  fsm::ControlCore core;
  std::array<kinematics::JointVector, 2> q;
  fsm::CoreInputs in;
  fsm::CoreOutputs out;
};

}  // namespace

TEST_F(CoreFixture, SilentRobotIsAFaultAndTheArmsHold) {
  in.t = 1.0;
  core.tick(in, out);  // no reading at all
  EXPECT_NE(out.status.faults & fsm::Faults::kRobotSilent, 0u);
  EXPECT_EQ(out.qdot[0].norm(), 0.0);
  EXPECT_EQ(out.qdot[1].norm(), 0.0);
}

TEST_F(CoreFixture, NanReadingIsRefusedAndNothingMoves) {
  tick();
  in.t += 0.02;
  in.robot.stamp_t = in.t;
  in.robot.q[0][3] = std::nan("");
  core.tick(in, out);
  EXPECT_NE(out.status.faults & fsm::Faults::kBadRobotReading, 0u);
  EXPECT_TRUE(out.qdot[0].allFinite());
  EXPECT_TRUE(out.qdot[1].allFinite());
}

TEST_F(CoreFixture, CommandsStayInsideLimitsAndRampDuringAJob) {
  target(1, 1);
  // The head finds the valve in the ROI straight away; the hand camera then sees it too.
  double max_jump = 0.0;
  std::array<kinematics::JointVector, 2> last{kinematics::JointVector::Zero(),
                                              kinematics::JointVector::Zero()};
  for (int i = 0; i < 1500; ++i) {
    in.cameras[0] = head_sees(in.t, i + 1, -200.0, true);
    in.cameras[1] = valve_seen(in.t, i + 1);
    in.cameras[2] = valve_seen(in.t, i + 1);
    tick();
    for (int s = 0; s < 2; ++s) {
      const kinematics::Arm& arm = s == 0 ? left : right;
      ASSERT_TRUE(out.qdot[s].allFinite());
      for (int j = 0; j < 7; ++j) {
        ASSERT_LE(std::abs(out.qdot[s][j]),
                  std::min(arm.velocity_limit()[j], params.control.joint_speed_limit) + 1e-9);
        ASSERT_GE(q[s][j], arm.lower()[j] - 1e-6);
        ASSERT_LE(q[s][j], arm.upper()[j] + 1e-6);
      }
      max_jump = std::max(max_jump, (out.qdot[s] - last[s]).cwiseAbs().maxCoeff());
      last[s] = out.qdot[s];
    }
  }
  EXPECT_NE(core.machine().state(), fsm::State::kIdle);
  EXPECT_LE(max_jump, params.joint_accel_limit * params.control.period_s + 1e-9);
}

TEST_F(CoreFixture, StaleHandDataNeverMovesTheArm) {
  target(1, 1);
  for (int i = 0; i < 300 && core.machine().state() != fsm::State::kArmSearch; ++i) {
    in.cameras[0] = head_sees(in.t, i + 1, -200.0, true);
    in.cameras[1] = valve_seen(in.t, i + 1);
    tick();
  }
  ASSERT_EQ(core.machine().state(), fsm::State::kArmSearch);
  // The hand camera's last result ages past the limit: the arm ramps down to zero and holds.
  const double frozen = in.t;
  for (int i = 0; i < 100; ++i) tick();
  EXPECT_GT(in.t - frozen, params.max_measurement_age_s);
  EXPECT_TRUE(out.status.stale_hold);
  EXPECT_EQ(out.qdot[0].norm(), 0.0);
  EXPECT_EQ(out.qdot[1].norm(), 0.0);
}

TEST_F(CoreFixture, AGarbageFrameLeavesTheLastGoodResultInUseUntilItAges) {
  target(1, 1);
  std::uint64_t seq = 0;
  for (int i = 0; i < 300 && core.machine().state() != fsm::State::kArmSearch; ++i) {
    ++seq;
    in.cameras[0] = head_sees(in.t, seq, -200.0, true);
    in.cameras[1] = valve_seen(in.t, seq);
    in.cameras[2] = valve_seen(in.t, seq);
    tick();
  }
  ASSERT_EQ(core.machine().state(), fsm::State::kArmSearch);
  // Every other frame is garbage (a wrong size the pipeline refused): the good ones between are
  // fresh, so the arm never holds for stale data.
  for (int i = 0; i < 100; ++i) {
    ++seq;
    fsm::CameraObservation o = valve_seen(in.t, seq);
    if (i % 2 == 1) o = fsm::CameraObservation{seq, in.t};  // frame_ok false, nothing measured
    in.cameras[0] = head_sees(in.t, seq, -200.0, true);
    in.cameras[1] = o;
    in.cameras[2] = o;
    tick();
    ASSERT_FALSE(out.status.stale_hold) << "tick " << i;
  }
  // Only garbage from now on: the last good result ages out, the arm holds, the camera is down.
  for (int i = 0; i < 150; ++i) {
    ++seq;
    in.cameras[1] = fsm::CameraObservation{seq, in.t};
    in.cameras[2] = fsm::CameraObservation{seq, in.t};
    tick();
  }
  EXPECT_TRUE(out.status.stale_hold);
  EXPECT_EQ(out.qdot[0].norm(), 0.0);
  EXPECT_NE(out.status.faults & fsm::Faults::kVisionDown, 0u);
}

TEST_F(CoreFixture, AHandCameraIsReportedDownOnlyAfterItsStepHasNeededItThatLong) {
  target(1, 1);
  // The head sweeps for 3 s (past vision_down_s) before the valve is in the ROI; no hand camera
  // has delivered a frame: none was needed.
  std::uint64_t seq = 0;
  while (in.t < 3.0) {
    in.cameras[0] = head_sees(in.t, ++seq, -200.0, false);
    tick();
    ASSERT_EQ(out.status.faults & fsm::Faults::kVisionDown, 0u) << "t " << in.t;
  }
  ASSERT_GT(in.t, params.vision_down_s);
  for (int i = 0; i < 200 && core.machine().state() != fsm::State::kArmSearch; ++i) {
    in.cameras[0] = head_sees(in.t, ++seq, -200.0, true);
    tick();
  }
  ASSERT_EQ(core.machine().state(), fsm::State::kArmSearch);
  const double needed_from = in.t;
  // Step 2 now needs the hand camera, which stays silent: down once that lasts vision_down_s.
  bool reported = false;
  while (!reported && in.t < needed_from + params.vision_down_s + 1.0) {
    tick();
    reported = (out.status.faults & fsm::Faults::kVisionDown) != 0u;
    if (reported) {
      EXPECT_GT(in.t - needed_from, params.vision_down_s - 0.05);
    }
  }
  EXPECT_TRUE(reported);
}

TEST_F(CoreFixture, NoCommandBringsTheArmsCloserThanTheGuard) {
  // The left arm goes out to its looking pose; the right arm is held where that way passes. The
  // left stops short of it (the ramp brakes within the guard's look-ahead) instead of going on.
  ASSERT_GT(params.arm_guard_m, 0.0);
  const kinematics::JointVector neutral = Eigen::Map<const kinematics::JointVector>(robot.neutral.data());
  kinematics::ArmData dl, dr;
  // Runs 600 ticks with the right arm held at `held`; the left arm's centre line every 10 ticks.
  auto run = [&](const kinematics::JointVector& held, std::vector<kinematics::CentreLine>* way) {
    fsm::ControlCore c(left, right, head, params);
    q[0] = neutral;
    q[1] = held;
    in = {};
    target(1, 1);
    double least = 1e9;
    for (int i = 0; i < 600; ++i) {
      in.t += params.control.period_s;
      in.robot.valid = true;
      in.robot.stamp_t = in.t;
      in.robot.q = q;
      in.cameras[0] = head_sees(in.t, i + 1, 200.0, true);  // on the left: the left arm goes
      for (int h = 1; h <= 2; ++h) {  // fresh hand frames that see nothing: step 2 goes on looking
        in.cameras[h] = {};
        in.cameras[h].seq = static_cast<std::uint64_t>(i + 1);
        in.cameras[h].capture_t = in.t;
        in.cameras[h].frame_ok = true;
      }
      c.tick(in, out);
      in.command = {};
      for (int s = 0; s < 2; ++s) q[s] += out.qdot[s] * params.control.period_s;
      const kinematics::CentreLine l = kinematics::centre_line(left, dl, q[0]);
      least = std::min(least, kinematics::centre_line_distance(l, kinematics::centre_line(right, dr, q[1])));
      if (way != nullptr && i % 10 == 0) way->push_back(l);
    }
    return std::make_pair(least, out.status.arm_guard_stops);
  };
  kinematics::JointVector away = neutral;
  away[0] = -1.5;  // the right arm swung out to its own side
  std::vector<kinematics::CentreLine> way;
  const auto [free_least, free_stops] = run(away, &way);
  ASSERT_GT(free_least, params.arm_guard_m + 0.05);
  EXPECT_EQ(free_stops, 0u);
  ASSERT_GT((q[0] - neutral).cwiseAbs().maxCoeff(), 0.3);  // the left arm did go somewhere
  // Right-arm postures clear of the left at its start that stand across its way.
  std::mt19937_64 rng(12);
  const kinematics::CentreLine start = way.front();
  int runs = 0;
  for (int k = 0; k < 20000 && runs < 8; ++k) {
    kinematics::JointVector held;
    for (int j = 0; j < 7; ++j) {
      std::uniform_real_distribution<double> u(right.lower()[j] + 0.1, right.upper()[j] - 0.1);
      held[j] = u(rng);
    }
    const kinematics::CentreLine r = kinematics::centre_line(right, dr, held);
    if (kinematics::centre_line_distance(start, r) < params.arm_guard_m + 0.05) continue;
    double nearest = 1e9;
    for (const auto& l : way) nearest = std::min(nearest, kinematics::centre_line_distance(l, r));
    if (nearest > 0.05) continue;
    ++runs;
    const auto [least, stops] = run(held, nullptr);
    EXPECT_GE(least, params.arm_guard_m - 0.01) << "posture " << k;
    EXPECT_GT(stops, 0u) << "posture " << k;
  }
  EXPECT_EQ(runs, 8);
}

TEST_F(CoreFixture, TicksDoNotAllocate) {
  target(2, 3);
  tick();
  int transitions = 0;
  testing_support::AllocationScope scope;
  for (int i = 0; i < 3000; ++i) {
    in.cameras[0] = head_sees(in.t, i + 1, 150.0, i > 100);
    in.cameras[1] = valve_seen(in.t, i + 1);
    in.cameras[2] = valve_seen(in.t, i + 1);
    if (i == 500) in.command.kind = fsm::CommandKind::kPause;
    if (i == 600) in.command.kind = fsm::CommandKind::kResume;
    tick();
    transitions += out.machine.transition.happened ? 1 : 0;
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_GE(transitions, 4);  // the ticks ran the procedure, not an idle loop
}
