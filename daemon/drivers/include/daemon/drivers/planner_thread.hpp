#pragma once
/// valved::PlannerThread: the daemon's planner, beside the control thread. The control tick posts
/// fsm::PlanRequest's through a wait-free queue and takes the answers from wait-free latest-value
/// boxes (one per fsm::PlanChannel); the planner thread runs fsm::Planner at normal priority on
/// the CPUs the control thread does not own (it inherits the daemon's affinity, set before any
/// thread starts). The arm holds while its plan is on the way: a tick or two.

#include <atomic>
#include <cstdint>
#include <thread>

#include "fsm/core_params.hpp"
#include "fsm/planner.hpp"
#include "kinematics/arm.hpp"
#include "rt/latest_value.hpp"
#include "rt/nothrow_copy.hpp"
#include "rt/spsc_queue.hpp"

namespace valved {

class PlannerThread final : public fsm::PlannerPort {
 public:
  /// The arms must outlive the planner.
  PlannerThread(const kinematics::Arm& left, const kinematics::Arm& right, const fsm::CoreParams& params);
  PlannerThread(const PlannerThread&) = delete;
  PlannerThread& operator=(const PlannerThread&) = delete;
  ~PlannerThread() override;

  /// Starts the thread (idempotent); `avoid_cpu` >= 0: it may run on every CPU but that one (the
  /// control thread's, when the process's affinity does not already leave it out). Throws
  /// std::system_error when no thread can be made.
  void start(int avoid_cpu = -1);
  /// Joins it; requests still queued are dropped. Idempotent.
  void stop() noexcept;
  bool running() const noexcept { return thread_.joinable(); }

  /// Control thread only. RT-safe.
  [[nodiscard]] bool post(const fsm::PlanRequest& request) noexcept override;
  [[nodiscard]] bool take(fsm::PlanChannel channel, std::uint32_t id, fsm::PlanAnswer& out) noexcept override;

  /// Requests answered so far (any thread).
  std::uint64_t answered() const noexcept { return answered_.load(std::memory_order_acquire); }
  /// Every request posted so far has been answered (the control thread's view).
  bool idle() const noexcept { return answered() == posted_.load(std::memory_order_relaxed); }

 private:
  void loop() noexcept;

  fsm::Planner planner_;
  rt::SpscQueue<fsm::PlanRequest, 8> requests_;
  rt::LatestValue<rt::NothrowCopy<fsm::PlanAnswer>> answers_[fsm::kPlanChannels];
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> answered_{0};
  std::atomic<std::uint64_t> posted_{0};
  std::thread thread_;
};

}  // namespace valved
