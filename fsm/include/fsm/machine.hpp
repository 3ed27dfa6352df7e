#pragma once
/// fsm::Machine: the operating procedure of sec. 4 (Fig. 6) as an explicit finite-state machine.
/// Pure: step() reads the inputs of one tick and writes that tick's outputs; no clock, threads,
/// I/O or allocation of its own, so the real-time daemon and the lock-step runner drive the very
/// same object and a test can feed it synthetic inputs step by step.
/// The steps themselves live in fsm/src/steps/; they return what should happen and only step()
/// applies a transition.

#include "fsm/alignment.hpp"
#include "fsm/detail/step_state.hpp"
#include "fsm/inputs.hpp"
#include "fsm/outputs.hpp"
#include "fsm/params.hpp"
#include "fsm/state.hpp"

namespace fsm {

namespace detail {
struct StepContext;
struct StepOutcome;
}  // namespace detail

class Machine {
 public:
  explicit Machine(const MachineParams& params) noexcept : params_(params) {}

  /// One tick. Never throws; every situation leads to a transition, a request or a counter.
  void step(const Inputs& in, Outputs& out) noexcept;

  State state() const noexcept { return state_; }
  /// Where the state is within its own procedure (kNone for states without phases).
  Phase phase() const noexcept;
  Reason last_reason() const noexcept { return last_reason_; }
  /// The state a pause or fault interrupted.
  State interrupted_state() const noexcept { return resume_state_; }
  bool has_job() const noexcept { return job_active_; }
  const Job& job() const noexcept { return job_.job; }
  const JobQueue& queue() const noexcept { return queue_; }
  kinematics::Side active_arm() const noexcept { return s_.side; }
  /// theta saved by Head Search [rad].
  double theta() const noexcept { return s_.theta; }
  /// Step 2's camera pose for the current (or last) job: where the arm looked from and returns to.
  const kinematics::Pose& looking_pose() const noexcept { return s_.looking; }
  const ValveEstimate& estimate() const noexcept { return job_.estimate; }
  int samples_collected() const noexcept { return s_.filter.size(); }
  /// Assumption A1 broken: more than one lit set seen, the machine refuses to pick one.
  bool multiple_lit_valves() const noexcept { return s_.multiple_lit; }
  /// The active hand camera's data is stale: the arm holds.
  bool holding_for_stale_data() const noexcept { return s_.stale_hold; }
  const MachineParams& params() const noexcept { return params_; }

 private:
  void step_states(const Inputs& in, Outputs& out) noexcept;
  void handle_command(detail::StepContext& c) noexcept;
  /// The one place a transition happens, with the job's end and the next one's start around it.
  void apply(const detail::StepOutcome& o, const Inputs& in, Outputs& out) noexcept;
  void go(State to, Reason why, const Inputs& in, Outputs& out) noexcept;
  void start_next_job(State first, const Inputs& in, Outputs& out) noexcept;
  void finish_job(bool success, Reason why, Outputs& out) noexcept;

  MachineParams params_;
  State state_ = State::kIdle;
  State resume_state_ = State::kIdle;
  Reason last_reason_ = Reason::kStart;
  double entered_t_ = 0.0;

  JobQueue queue_;
  bool job_active_ = false;
  std::uint32_t next_job_id_ = 1;
  detail::JobContext job_;  ///< what the current (or last) job owns
  detail::StepState s_;     ///< what the steps share across jobs
};

}  // namespace fsm
