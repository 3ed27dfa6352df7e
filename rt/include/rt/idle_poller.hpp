#pragma once
/// Keeps one CPU from halting between two cycles of the real-time thread pinned to it, as the
/// kernel's idle=poll would for every CPU: a SCHED_IDLE thread pinned to that CPU spins there, so
/// it runs only when nothing else wants the CPU and yields to a woken thread at once. On a VM whose
/// idle vCPU halts (and on hardware with deep C-states and no cpuidle governor to keep it shallow)
/// waking from the halt costs more than the cycle itself; the price is that CPU's idle power.
/// Start-up and shutdown only; nothing in here runs on the real-time thread.

#include <atomic>

#include <pthread.h>
#include <sys/types.h>

#include "rt/rt_setup.hpp"

namespace rt {

class IdlePoller {
 public:
  /// Starts the spinning thread on `cpu` and waits until it is pinned and at SCHED_IDLE, or has
  /// given up: refusals (no such CPU, not one this thread may use, cpu < 0) are values in item().
  explicit IdlePoller(int cpu);
  /// Stops and joins the thread.
  ~IdlePoller();
  IdlePoller(const IdlePoller&) = delete;
  IdlePoller& operator=(const IdlePoller&) = delete;

  const RtItem& item() const noexcept { return item_; }  ///< obtained, or refused and why
  /// The spinning thread's kernel id while it spins (obtained), else 0: for status and tests.
  pid_t tid() const noexcept { return tid_; }

 private:
  static void* entry(void* self) noexcept;
  void body() noexcept;

  int cpu_;
  RtItem item_;
  pid_t tid_ = 0;
  pthread_t thread_{};
  bool joinable_ = false;
  std::atomic<bool> stop_{false};
  std::atomic<int> phase_{0};  // 0: setting up, 1: item_ ready
};

}  // namespace rt
