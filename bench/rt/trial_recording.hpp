#pragma once
/// What the latency bench feeds the real control core on the rt thread: one closed-loop trial of
/// the procedure recorded beforehand in lock-step (sim::World, the rendered cameras and the
/// vision pipelines, and fsm::ControlCore, as valved::LockstepRunner runs them), tick by tick:
/// the simulator's joint reading, each camera result at the tick it became available, the
/// operator's commands, and the core's commands. The rendering and vision never run on the rt
/// thread (they would not in the daemon either); the rt thread only replays their results.
///
/// A fresh core given the same inputs computes the same commands, bit for bit: replaying the
/// recording is the recorded closed-loop trial (robot in the loop) run again on the rt thread, and
/// CoreReplay counts the ticks where it was not (a missed period makes the core hold, as it must).

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "daemon/config/config.hpp"
#include "daemon/drivers/planner_thread.hpp"
#include "fsm/control_core.hpp"
#include "kinematics/robot_description.hpp"
#include "rt/clock.hpp"
#include "rt/cycle_info.hpp"
#include "rt/latency_histogram.hpp"

namespace bench_rt {

/// A camera result and the tick from which the control thread has it.
struct TimedObservation {
  std::int64_t tick = 0;
  fsm::CameraObservation observation;
};

/// An operator command and the tick it was issued at (at most one reaches the core per tick).
struct TimedCommand {
  std::int64_t tick = 0;
  fsm::Command command;
};

/// One tick of the recorded trial.
struct RecordedTick {
  double t = 0.0;  ///< tick time [s], the clock of every stamp below
  fsm::RobotReading robot;
  std::array<kinematics::JointVector, 2> qdot{kinematics::JointVector::Zero(),
                                              kinematics::JointVector::Zero()};  ///< what the core sent
  double head_velocity = 0.0;
  fsm::State state = fsm::State::kIdle;  ///< after the tick
};

struct TrialRecording {
  std::vector<RecordedTick> ticks;
  std::array<std::vector<TimedObservation>, fsm::kCameras> observations;  ///< by camera, by tick
  std::vector<TimedCommand> commands;                                     ///< by tick
  std::uint64_t frames = 0;                                               ///< rendered and processed
  double wall_s = 0.0;                                                    ///< time the recording took

  /// First tick whose state (after the tick) is `s`; -1 when none.
  std::int64_t first_tick_in(fsm::State s) const noexcept;
};

/// Records the daemon's scene (config.backend.scene, seed config.backend.seed) in lock-step from
/// t = 0 until `until(recording)` returns true after a tick, or `max_sim_s` of simulated time.
/// Throws what the loaders and sim::World throw.
TrialRecording record_trial(const valved::Config& config, const kinematics::RobotDescription& robot,
                            double max_sim_s, const std::function<bool(const TrialRecording&)>& until);

/// Writes the recording to `path` as raw bytes of this build's structs (for the same binary to
/// read back with load_recording, e.g. under valgrind, where rendering would take minutes); false
/// on an I/O error.
bool save_recording(const TrialRecording& recording, const char* path);
/// Reads what save_recording wrote; false (and `recording` unspecified) on an I/O or size error.
bool load_recording(const char* path, TrialRecording& recording);

/// The rt callback: the real fsm::ControlCore fed from a TrialRecording, as the daemon's control
/// thread feeds it from its backends (newest reading, newest result of each camera, at most one
/// command per tick, the loop's missed periods). RT-safe: everything is preallocated.
class CoreReplay {
 public:
  static constexpr int kMaxTransitions = 256;
  struct TransitionRecord {
    double t = 0.0;
    fsm::State from = fsm::State::kIdle, to = fsm::State::kIdle;
    fsm::Reason reason = fsm::Reason::kNone;
  };

  /// `planner_thread`: the core plans on a valved::PlannerThread, as the daemon's does (start it
  /// with start_planner); else in the tick that asks.
  CoreReplay(const TrialRecording& recording, const kinematics::RobotDescription& robot,
             const fsm::CoreParams& params, bool planner_thread = false);

  /// Starts the planner thread, off `rt_cpu`.
  void start_planner(int rt_cpu) {
    if (planner_) planner_->start(rt_cpu);
  }

  /// Ticks the core through the recording's first `ticks` ticks here (set-up, not RT), so the rt
  /// thread goes on from there.
  void fast_forward(std::int64_t ticks) noexcept;

  rt::CycleAction on_cycle(const rt::CycleInfo& info) noexcept;

  // Results; read after the rt thread has been joined.
  std::int64_t next_tick() const noexcept { return next_; }
  std::uint64_t mismatched_ticks() const noexcept { return mismatched_; }  ///< commands != recorded
  std::uint64_t ticks_past_end() const noexcept { return past_end_; }      ///< recording ran out
  int transitions() const noexcept { return transition_count_; }           ///< all, even past the array
  const TransitionRecord& transition(int i) const noexcept { return transitions_[i]; }
  int stored_transitions() const noexcept { return std::min(transition_count_, kMaxTransitions); }
  std::uint32_t states_visited() const noexcept { return states_visited_; }  ///< bit per fsm::State
  /// Time of core.tick() alone, by the state the tick started in (where the compute goes).
  const rt::LatencyHistogram& tick_time(fsm::State s) const noexcept {
    return tick_time_[static_cast<std::size_t>(s)];
  }
  const fsm::ControlCore& core() const noexcept { return core_; }

 private:
  void feed(std::int64_t k, std::uint32_t missed, bool overrun_fault) noexcept;

  const TrialRecording& rec_;
  kinematics::Arm left_, right_;
  kinematics::Head head_;
  std::unique_ptr<valved::PlannerThread> planner_;
  fsm::ControlCore core_;
  fsm::CoreInputs in_;
  fsm::CoreOutputs out_;
  std::int64_t next_ = 0;  ///< the recorded tick the next cycle stands for
  std::array<std::size_t, fsm::kCameras> camera_cursor_{};
  std::size_t command_cursor_ = 0;
  std::uint64_t mismatched_ = 0;
  std::uint64_t past_end_ = 0;
  std::array<TransitionRecord, kMaxTransitions> transitions_{};
  int transition_count_ = 0;
  std::uint32_t states_visited_ = 0;
  rt::MonotonicClock clock_;
  std::array<rt::LatencyHistogram, fsm::kStateCount> tick_time_{};
};

}  // namespace bench_rt
