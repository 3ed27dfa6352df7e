// The planner beside the control tick: it answers what it was asked, and a core whose plans come
// ticks late holds its arm while it waits and then runs the procedure as it would have.
#include "fsm/planner.hpp"

#include <vector>

#include <gtest/gtest.h>

#include "core_model.hpp"
#include "fsm/control_core.hpp"
#include "kinematics/forward_kinematics.hpp"

namespace {

using kinematics::JointVector;

/// Answers like InlinePlanner, but only `delay` ticks (advance() calls) after the request.
class LatePlanner final : public fsm::PlannerPort {
 public:
  LatePlanner(const kinematics::Arm& left, const kinematics::Arm& right, const fsm::CoreParams& params,
              int delay)
      : planner_(left, right, params), delay_(delay) {}

  bool post(const fsm::PlanRequest& request) noexcept override {
    Slot& s = slots_[static_cast<int>(fsm::channel_of(request.kind))];
    s.answer = planner_.solve(request);
    s.ready_tick = tick_ + delay_;
    ++posted_;
    return true;
  }
  bool take(fsm::PlanChannel channel, std::uint32_t id, fsm::PlanAnswer& out) noexcept override {
    Slot& s = slots_[static_cast<int>(channel)];
    if (s.answer.id != id || tick_ < s.ready_tick) return false;
    out = s.answer;
    return true;
  }
  void advance() { ++tick_; }
  /// A motion plan was asked for and is not there yet.
  bool motion_waiting() const {
    const Slot& s = slots_[static_cast<int>(fsm::PlanChannel::kMotion)];
    return s.answer.id != 0 && tick_ < s.ready_tick;
  }
  int posted() const { return posted_; }

 private:
  struct Slot {
    fsm::PlanAnswer answer;
    long ready_tick = 0;
  };
  fsm::Planner planner_;
  int delay_;
  long tick_ = 0;
  int posted_ = 0;
  Slot slots_[fsm::kPlanChannels];
};

class PlannerFixture : public ::testing::Test, protected testing_support::CoreModel {
 protected:
  /// A reach question for the left arm: hold a pose 0.15 m in front of where its gripper is now.
  fsm::PlanRequest reach_request(std::uint32_t id) {
    kinematics::ArmData data;
    fsm::PlanRequest r;
    r.id = id;
    r.kind = fsm::PlanKind::kReach;
    r.side = kinematics::Side::kLeft;
    r.q = neutral;
    r.reach.ask = true;
    r.reach.side = kinematics::Side::kLeft;
    r.reach.target = kinematics::forward(left, data, neutral, kinematics::ToolFrame::kGripper);
    r.reach.line_end = r.reach.target;
    r.reach.line_end.translation() += 0.15 * r.reach.target.linear().col(2);
    r.reach.rolls = 4;
    r.reach.roll_step_rad = 1.5707963;
    r.reach.good_margin = 0.2;
    return r;
  }

  /// The synthetic job of control_core_test: the head sees the valve in its ROI, the hand cameras
  /// see it 0.35 m ahead; a perfect robot integrates the commands. Returns the states entered.
  struct Run {
    std::vector<fsm::State> states;
    int held_ticks = 0;         ///< ticks a motion plan was on the way
    int held_ticks_moving = 0;  ///< ... on which the active arm's command grew in some joint
  };
  Run run(fsm::ControlCore& core, LatePlanner* late, int ticks) {
    std::array<JointVector, 2> q{neutral, neutral};
    q[1][0] = -neutral[0];
    fsm::CoreInputs in;
    fsm::CoreOutputs out;
    in.command.kind = fsm::CommandKind::kTarget;
    in.command.id = 7;
    in.command.job_count = 1;
    in.command.jobs[0].valve = {1, 1};
    in.command.jobs[0].angle_rad = 1.5;
    Run r;
    std::array<JointVector, 2> last{JointVector::Zero(), JointVector::Zero()};
    std::uint32_t waiting_for = 0;
    for (int i = 0; i < ticks; ++i) {
      in.t += params.control.period_s;
      in.robot.valid = true;
      in.robot.stamp_t = in.t;
      in.robot.q = q;
      for (int c = 0; c < fsm::kCameras; ++c) {
        fsm::CameraObservation& o = in.cameras[c];
        o = {};
        o.seq = static_cast<std::uint64_t>(i + 1);
        o.capture_t = in.t;
        o.frame_ok = true;
        o.lit_sets = 1;
        if (c == 0) {
          o.in_roi = true;
          o.centre_u_px = params.head_camera.cx - 200.0;
          o.centre_v_px = params.head_camera.cy;
        } else {
          o.has_pose = true;
          o.p_cam = Eigen::Vector3d(0.01, -0.02, 0.35);
          o.n_cam = Eigen::Vector3d(0.1, 0.0, -1.0).normalized();
          o.led_cam = Eigen::Vector3d(1, 1, 0).normalized();
        }
      }
      const int posted_before = late != nullptr ? late->posted() : 0;
      core.tick(in, out);
      // The request whose plan is on the way (a later request drops it).
      if (late != nullptr && late->posted() > posted_before) waiting_for = out.machine.arm.id;
      if (late != nullptr && late->motion_waiting() && out.machine.arm.id == waiting_for) {
        ++r.held_ticks;
        const int s = static_cast<int>(out.machine.arm.side);
        if ((out.qdot[s].cwiseAbs().array() > last[s].cwiseAbs().array() + 1e-12).any())
          ++r.held_ticks_moving;
      }
      if (late != nullptr) late->advance();
      for (int s = 0; s < 2; ++s) {
        q[s] += out.qdot[s] * params.control.period_s;
        last[s] = out.qdot[s];
      }
      if (out.machine.transition.happened) r.states.push_back(out.machine.transition.to);
      in.command = {};
    }
    return r;
  }
};

}  // namespace

TEST_F(PlannerFixture, InlineAnswersTheRequestItWasAskedOnceAndAsThePlannerDoes) {
  fsm::InlinePlanner inline_planner(left, right, params);
  fsm::Planner planner(left, right, params);
  const fsm::PlanRequest r = reach_request(5);
  ASSERT_TRUE(inline_planner.post(r));
  fsm::PlanAnswer a;
  EXPECT_FALSE(inline_planner.take(fsm::PlanChannel::kReach, 4, a));   // not the one asked
  EXPECT_FALSE(inline_planner.take(fsm::PlanChannel::kMotion, 5, a));  // not its channel
  ASSERT_TRUE(inline_planner.take(fsm::PlanChannel::kReach, 5, a));
  EXPECT_FALSE(inline_planner.take(fsm::PlanChannel::kReach, 5, a));  // taken once
  const fsm::PlanAnswer b = planner.solve(r);
  EXPECT_EQ(a.id, 5u);
  EXPECT_TRUE(a.reach.answered);
  EXPECT_TRUE(a.reach.reachable);  // a pose the arm holds now, and a short line ahead of it
  EXPECT_EQ(a.reach.margin, b.reach.margin);
}

TEST_F(PlannerFixture, ACoreWhosePlansComeLateHoldsItsArmAndRunsTheSameProcedure) {
  constexpr int kTicks = 6000;
  fsm::ControlCore inline_core(left, right, head, params);
  const Run now = run(inline_core, nullptr, kTicks);
  LatePlanner late(left, right, params, 3);
  fsm::ControlCore late_core(left, right, head, params, &late);
  const Run later = run(late_core, &late, kTicks);

  ASSERT_GE(now.states.size(), 8u);  // the job went through the steps, a park among them
  EXPECT_GT(late.posted(), 0);       // and asked for plans on the way
  EXPECT_GT(later.held_ticks, 0);
  EXPECT_EQ(later.held_ticks_moving, 0);  // waiting, the commands only ever ramp down
  // The same steps in the same order (a few ticks later each time a plan was waited for).
  const std::size_t n = std::min(now.states.size(), later.states.size());
  ASSERT_GE(n + 1, now.states.size());
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(later.states[i], now.states[i]) << "transition " << i;
}
