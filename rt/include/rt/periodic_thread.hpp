#pragma once
/// The real-time thread: applies RtSetup on itself, then runs a PeriodicLoop on CLOCK_MONOTONIC,
/// calling a CycleCallback every period until stopped. Publishes a LoopSummary for status. With
/// rt.idle_poll an IdlePoller keeps its CPU awake from start() until the thread is joined.

#include <atomic>
#include <cstddef>
#include <memory>
#include <string>

#include <pthread.h>

#include "rt/clock.hpp"
#include "rt/cycle_info.hpp"
#include "rt/idle_poller.hpp"
#include "rt/latest_value.hpp"
#include "rt/loop_stats.hpp"
#include "rt/periodic_loop.hpp"
#include "rt/rt_setup.hpp"

namespace rt {

/// How to run a periodic thread.
struct ThreadConfig {
  std::string name = "valved-rt";     ///< thread name (first 15 characters), shown by top and ps
  LoopConfig loop;                    ///< period, late-cycle limit, summary rate
  RtPolicy rt;                        ///< priority, affinity, memory locking, enforce or try
  std::size_t stack_bytes = 1 << 20;  ///< thread stack (locked whole under mlockall), >= 4x prefault
};

/// A thread running `callback` every `loop.period_ns` on absolute deadlines. start() and stop() are
/// set-up calls (not RT-safe); the cycle itself allocates nothing and takes no lock.
class PeriodicThread {
 public:
  PeriodicThread() = default;
  PeriodicThread(const PeriodicThread&) = delete;
  PeriodicThread& operator=(const PeriodicThread&) = delete;
  /// Stops and joins.
  ~PeriodicThread();

  /// Creates the thread, which applies the RT set-up and reports it before its first cycle; returns
  /// that outcome. When !outcome.accepted() (enforce mode and something refused) the thread exits
  /// without running a cycle. Throws std::invalid_argument on a bad config and std::system_error
  /// when the thread cannot be created or is already started.
  RtOutcome start(const ThreadConfig& config, CycleCallback callback);

  /// Asks the loop to stop after the current cycle (at most one period away). Any thread, RT-safe,
  /// async-signal-safe.
  void request_stop() noexcept { stop_.store(true, std::memory_order_release); }

  /// request_stop() and join(). Idempotent.
  void stop();

  /// Waits for the thread to end (after request_stop() or the callback returning kStop).
  void join();

  /// True from a successful start until the loop exits.
  bool running() const noexcept { return running_.load(std::memory_order_acquire); }

  /// The newest summary the loop published (every loop.summary_every cycles and on exit); false if
  /// none yet. One reader thread only (the status thread). RT-safe.
  bool latest_summary(LoopSummary& out) noexcept { return summaries_.read(out) != 0; }

  /// Full statistics; only valid after join() (the loop's thread owns them while it runs).
  const LoopStats& stats() const;

  /// The outcome of the RT set-up of the last start().
  const RtOutcome& rt_outcome() const noexcept { return outcome_; }

 private:
  static void* entry(void* self) noexcept;
  void body() noexcept;

  ThreadConfig config_;
  CycleCallback callback_;
  MonotonicClock clock_;
  std::unique_ptr<PeriodicLoop<MonotonicClock>> loop_;
  std::unique_ptr<IdlePoller> poller_;  // made before the thread, ended after it
  LatestValue<LoopSummary> summaries_;
  RtOutcome outcome_;
  pthread_t thread_{};
  bool joinable_ = false;
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::atomic<int> phase_{0};  // 0: setting up, 1: outcome ready
};

}  // namespace rt
