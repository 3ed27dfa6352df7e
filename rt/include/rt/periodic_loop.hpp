#pragma once
/// The deadline logic of a periodic loop, independent of threads: releases on an absolute grid
/// t0 + k * period, wake-up latency and compute time into histograms, overruns and missed periods
/// counted and reported to the callback. PeriodicThread runs it on MonotonicClock; tests run it on
/// SimulatedClock, step by step.

#include <atomic>
#include <cstdint>
#include <stdexcept>

#include "rt/cycle_info.hpp"
#include "rt/latest_value.hpp"
#include "rt/loop_stats.hpp"

namespace rt {

/// Timing parameters of a periodic loop.
struct LoopConfig {
  std::int64_t period_ns = 20'000'000;     ///< release period (the paper's control rate: 20 ms)
  std::uint32_t max_consecutive_late = 3;  ///< late cycles in a row tolerated before overrun_fault
  std::uint32_t summary_every = 50;        ///< publish a LoopSummary every this many cycles (>= 1)
  /// -1: the first release is one period after start(). Otherwise releases fall on the clock's
  /// grid phase_ns + k * period_ns (0 <= phase_ns < period_ns), the first of them at least one
  /// period after start(): two loops on one grid keep a known offset (see bench/rt).
  std::int64_t phase_ns = -1;
};

/// Deadline bookkeeping of one loop on a Clock (see clock.hpp for the interface). Not thread-safe:
/// one thread calls wait_next()/finish_cycle(); stats() is read by it or after it stopped.
template <class Clock>
class PeriodicLoop {
 public:
  /// Throws std::invalid_argument on a period <= 0 or summary_every == 0 (set-up time only).
  PeriodicLoop(Clock& clock, const LoopConfig& config) : clock_(&clock), config_(config) {
    if (config_.period_ns <= 0) throw std::invalid_argument("rt::LoopConfig: period_ns must be > 0");
    if (config_.summary_every == 0) throw std::invalid_argument("rt::LoopConfig: summary_every must be >= 1");
    if (config_.phase_ns < -1 || config_.phase_ns >= config_.period_ns)
      throw std::invalid_argument("rt::LoopConfig: phase_ns must be -1 or in [0, period_ns)");
  }

  /// Sets the first release time (absolute, clock ns). Call once before the first wait_next().
  void start_at(std::int64_t first_release_ns) noexcept {
    next_release_ns_ = first_release_ns;
    started_ = true;
  }

  /// First release one period from now, or the first grid instant after that (LoopConfig::phase_ns).
  void start() noexcept {
    const std::int64_t earliest = clock_->now_ns() + config_.period_ns;
    if (config_.phase_ns < 0) return start_at(earliest);
    // The grid instant at or after `earliest`; the remainder is taken >= 0 for any clock origin.
    std::int64_t into = (earliest - config_.phase_ns) % config_.period_ns;
    if (into < 0) into += config_.period_ns;
    start_at(into == 0 ? earliest : earliest + config_.period_ns - into);
  }

  /// Sleeps until the next release and returns this cycle's timing. RT-safe.
  CycleInfo wait_next() noexcept {
    if (!started_) start();
    const std::int64_t release = next_release_ns_;
    const bool overran = overran_;
    clock_->sleep_until_ns(release);
    const std::int64_t wake = clock_->now_ns();

    CycleInfo info;
    info.cycle = stats_.cycles;
    info.period_ns = config_.period_ns;
    info.wake_ns = wake;
    info.previous_overrun = overran;
    // Releases that passed while we were late are skipped, not run back to back: the control core
    // wants the present, and the grid keeps its phase.
    const std::int64_t late_by = wake - release;
    const std::int64_t missed = late_by >= config_.period_ns ? late_by / config_.period_ns : 0;
    info.missed_periods = static_cast<std::uint32_t>(missed);
    info.release_ns = release + missed * config_.period_ns;
    info.wake_latency_ns = wake - info.release_ns;
    info.dt_ns = stats_.cycles == 0 ? 0 : wake - last_wake_ns_;

    // A cycle entered straight from an overrun never slept: its delay is compute, not the scheduler.
    if (!overran) stats_.wake_latency.record(missed > 0 ? late_by : info.wake_latency_ns);
    stats_.missed_periods += static_cast<std::uint64_t>(missed);
    if (info.late()) {
      ++stats_.late_cycles;
      ++late_run_;
    } else {
      late_run_ = 0;
    }
    if (late_run_ > stats_.longest_late_run) stats_.longest_late_run = late_run_;
    info.consecutive_late = late_run_;
    info.overrun_fault = late_run_ > config_.max_consecutive_late;
    if (info.overrun_fault) stats_.overrun_fault = true;

    last_wake_ns_ = wake;
    next_release_ns_ = info.release_ns + config_.period_ns;
    return info;
  }

  /// Ends the cycle begun by the last wait_next(): records its compute time. RT-safe.
  void finish_cycle() noexcept {
    const std::int64_t end = clock_->now_ns();
    stats_.compute.record(end - last_wake_ns_);
    overran_ = end > next_release_ns_;
    if (overran_) ++stats_.overruns;
    ++stats_.cycles;
  }

  /// Runs cycles until stop is set, the callback returns kStop, or max_cycles (0: no limit) ran.
  /// Publishes a summary into *summaries (if given) every summary_every cycles and on exit; the
  /// last one has finished = true. Returns the cycles run. RT-safe if the callback is.
  std::uint64_t run(CycleCallback callback, const std::atomic<bool>& stop,
                    LatestValue<LoopSummary>* summaries = nullptr, std::uint64_t max_cycles = 0) noexcept {
    std::uint64_t ran = 0;
    while (!stop.load(std::memory_order_acquire) && (max_cycles == 0 || ran < max_cycles)) {
      const CycleInfo info = wait_next();
      const CycleAction action = callback(info);
      finish_cycle();
      ++ran;
      if (summaries != nullptr && stats_.cycles % config_.summary_every == 0)
        summaries->write(summarize(stats_));
      if (action == CycleAction::kStop) break;
    }
    if (summaries != nullptr) {
      LoopSummary last = summarize(stats_);
      last.finished = true;
      summaries->write(last);
    }
    return ran;
  }

  const LoopStats& stats() const noexcept { return stats_; }                  ///< what was measured so far
  const LoopConfig& config() const noexcept { return config_; }               ///< the timing parameters
  std::int64_t next_release_ns() const noexcept { return next_release_ns_; }  ///< upcoming release

 private:
  Clock* clock_;
  LoopConfig config_;
  LoopStats stats_;
  std::int64_t next_release_ns_ = 0;
  std::int64_t last_wake_ns_ = 0;
  std::uint32_t late_run_ = 0;
  bool overran_ = false;
  bool started_ = false;
};

}  // namespace rt
