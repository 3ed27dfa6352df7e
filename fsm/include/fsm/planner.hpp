#pragma once
/// fsm::Planner: the planning work around a motion, taken off the control tick. A posture plan
/// (inverse kinematics over seeds and grips, the joint path's clearance), a reach query (step 3)
/// and a joint path's clearance cost up to a millisecond or more; the 20 ms tick keeps to the
/// control law (as ros2_control and libfranka do) and hands these to a PlannerPort.
/// The core asks and waits: the arm holds while its plan is on the way, the machine waits for
/// its reach answer as it always has. `InlinePlanner` answers at once, in the caller's tick
/// (lock-step, tests: deterministic); the daemon's planner thread answers a tick or two later.
/// Pure: no threads, clock or allocation here.

#include <cstdint>

#include "fsm/core_params.hpp"
#include "fsm/inputs.hpp"
#include "fsm/joint_legs.hpp"
#include "fsm/outputs.hpp"
#include "fsm/posture_plan.hpp"
#include "kinematics/arm.hpp"
#include "kinematics/arm_clearance.hpp"
#include "kinematics/arm_data.hpp"
#include "kinematics/control_law.hpp"

namespace fsm {

enum class PlanKind : std::uint8_t {
  kPosture,    ///< a planned pose (ArmRequest::plan): its posture, and the retreat before it
  kJointPath,  ///< a joint-space move: does its straight path keep clear of the other arm
  kLegs,       ///< a planned pose's joint-space part, from where the arm now stands: its legs
  kReach,      ///< step 3: could this arm make steps 5 and 6 (ReachQuery)
};

/// The two answers a core waits for at once: its motion's, and the machine's reach question.
enum class PlanChannel : std::uint8_t { kMotion, kReach };
inline constexpr int kPlanChannels = 2;

constexpr PlanChannel channel_of(PlanKind k) noexcept {
  return k == PlanKind::kReach ? PlanChannel::kReach : PlanChannel::kMotion;
}

/// Everything a plan needs, copied at the tick it was asked: the planner never reads the core.
struct PlanRequest {
  std::uint32_t id = 0;  ///< the core's serial; an answer names the request it answers
  PlanKind kind = PlanKind::kPosture;
  kinematics::Side side = kinematics::Side::kLeft;
  kinematics::JointVector q = kinematics::JointVector::Zero();  ///< the arm's posture when asked
  kinematics::CentreLine other{};                               ///< the other arm, holding where it stands
  double apart_m = 0.0;                                         ///< the two arms' distance when asked
  ArmRequest motion;  ///< kPosture: the request; kJointPath: its joint_target
  kinematics::JointVector goal = kinematics::JointVector::Zero();  ///< kLegs: the posture to reach
  ReachQuery reach;                                                ///< kReach
};

struct PlanAnswer {
  std::uint32_t id = 0;  ///< the request answered (0: none)
  PlanKind kind = PlanKind::kPosture;
  PosturePlan plan;  ///< kPosture
  /// kPosture with a joint-space part: first back straight out to retreat_pose (false when that
  /// closes on the other arm, or no posture holds it).
  bool retreat = false;
  kinematics::Pose retreat_pose = kinematics::Pose::Identity();
  bool clear = false;  ///< kJointPath, kLegs: the path keeps clear of the other arm
  JointLegs legs;      ///< kLegs: the legs to take (straight when the lifted swing does not keep clear)
  ReachAnswer reach;   ///< kReach
};

/// The work itself, with its own workspace: one Planner per thread that plans.
class Planner {
 public:
  /// The arms must outlive the planner.
  Planner(const kinematics::Arm& left, const kinematics::Arm& right, const CoreParams& params) noexcept;

  /// Bounded work, no allocation.
  [[nodiscard]] PlanAnswer solve(const PlanRequest& request) noexcept;

 private:
  bool legs_keep_clear(const kinematics::Arm& arm, const kinematics::JointVector& q, const JointLegs& legs,
                       const kinematics::CentreLine& other) noexcept;

  const kinematics::Arm* arms_[2];
  CoreParams params_;
  kinematics::ArmData data_;
};

/// How the core reaches a planner. Both calls are made by the control thread only and must be
/// RT-safe: no blocking, no allocation.
class PlannerPort {
 public:
  virtual ~PlannerPort() = default;
  /// Hands the request over; false when it cannot be taken now (the core asks again next tick).
  [[nodiscard]] virtual bool post(const PlanRequest& request) noexcept = 0;
  /// The answer to request `id` on its channel, once it is there.
  [[nodiscard]] virtual bool take(PlanChannel channel, std::uint32_t id, PlanAnswer& out) noexcept = 0;
};

/// Answers in post(): the plan is ready in the very tick that asked.
class InlinePlanner final : public PlannerPort {
 public:
  InlinePlanner(const kinematics::Arm& left, const kinematics::Arm& right, const CoreParams& params) noexcept
      : planner_(left, right, params) {}

  [[nodiscard]] bool post(const PlanRequest& request) noexcept override;
  [[nodiscard]] bool take(PlanChannel channel, std::uint32_t id, PlanAnswer& out) noexcept override;

 private:
  Planner planner_;
  PlanAnswer answers_[kPlanChannels];
};

}  // namespace fsm
