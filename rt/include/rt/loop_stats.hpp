#pragma once
/// Timing statistics of a periodic loop: full histograms (read when the loop is stopped) and a
/// small trivially-copyable summary published while it runs (for status).

#include <cstdint>
#include <string>

#include "rt/latency_histogram.hpp"

namespace rt {

/// Everything a loop measured. Written by the loop's thread only.
struct LoopStats {
  LatencyHistogram wake_latency;       ///< wake-up latency of cycles that slept to their release, ns
  LatencyHistogram compute;            ///< callback time of every cycle, ns
  std::uint64_t cycles = 0;            ///< cycles run
  std::uint64_t overruns = 0;          ///< cycles whose compute ran past the next release
  std::uint64_t missed_periods = 0;    ///< releases skipped because the loop was late
  std::uint64_t late_cycles = 0;       ///< cycles that started late (overrun or missed periods)
  std::uint32_t longest_late_run = 0;  ///< most late cycles in a row
  bool overrun_fault = false;          ///< latched: a late run exceeded the configured limit
};

/// Fixed-size snapshot of LoopStats for status. Trivially copyable.
struct LoopSummary {
  std::uint64_t cycles = 0;            ///< cycles run
  std::uint64_t overruns = 0;          ///< cycles whose compute ran past the next release
  std::uint64_t missed_periods = 0;    ///< releases skipped
  std::uint64_t late_cycles = 0;       ///< cycles that started late
  std::uint32_t longest_late_run = 0;  ///< most late cycles in a row
  bool overrun_fault = false;          ///< latched overrun fault
  bool finished = false;               ///< the loop has exited (last summary)
  LatencySummary wake_latency;         ///< ns
  LatencySummary compute;              ///< ns
};

/// The summary of stats (scans both histograms: a few microseconds). RT-safe.
inline LoopSummary summarize(const LoopStats& stats) noexcept {
  LoopSummary s;
  s.cycles = stats.cycles;
  s.overruns = stats.overruns;
  s.missed_periods = stats.missed_periods;
  s.late_cycles = stats.late_cycles;
  s.longest_late_run = stats.longest_late_run;
  s.overrun_fault = stats.overrun_fault;
  s.wake_latency = stats.wake_latency.summary();
  s.compute = stats.compute.summary();
  return s;
}

/// One status line, e.g. "cycles 1500, wake p50/p99/max 76/446/993 us, compute 13/40/962 us,
/// overruns 0, missed periods 0, late 0 (longest run 0), overrun fault: no". Not RT-safe (allocates).
std::string describe(const LoopSummary& summary);

}  // namespace rt
