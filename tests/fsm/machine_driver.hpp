#pragma once
// The stand-in for the control core that the Machine tests drive it with (tests/fsm/*_steps_test.cpp,
// machine_test.cpp).
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "fsm/machine.hpp"

using fsm::ArmMode;
using fsm::CommandKind;
using fsm::Machine;
using fsm::Reason;
using fsm::State;
using kinematics::Direction;
using kinematics::Side;

namespace machine_test {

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
      // The head pans at the speed asked (none: straight to the target), as the core steps it.
      if (out.head.move) {
        const double to_go = out.head.target_rad - in.head_angle;
        const double step = out.head.speed_rad_s * kDt;
        in.head_angle = step > 0.0 && std::abs(to_go) > step ? in.head_angle + std::copysign(step, to_go)
                                                             : out.head.target_rad;
      }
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
  void target(int panel, int valve, kinematics::Direction d = kinematics::Direction::kClockwise,
              double angle = 1.57) {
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
    target(2, 4, kinematics::Direction::kClockwise, angle);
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

}  // namespace machine_test
