#pragma once
/// The clocks a periodic loop runs on: the real monotonic clock, or a simulated one a test steps
/// by hand, so the same deadline logic is checked deterministically and then run for real.

#include <cstdint>

namespace rt {

/// CLOCK_MONOTONIC in nanoseconds; sleeps on absolute deadlines (clock_nanosleep TIMER_ABSTIME),
/// so a late wake-up never shifts the following deadlines. RT-safe (no allocation, no lock).
struct MonotonicClock {
  /// Now, in ns since an arbitrary fixed origin.
  std::int64_t now_ns() noexcept;
  /// Sleeps until now_ns() >= deadline_ns (returns at once if it already is); retries on EINTR.
  void sleep_until_ns(std::int64_t deadline_ns) noexcept;
};

/// A clock that moves only when told: sleeping jumps to the deadline plus an optional injected
/// wake-up latency, and advance() stands for compute time. For tests; single-threaded.
class SimulatedClock {
 public:
  explicit SimulatedClock(std::int64_t start_ns = 0) noexcept : now_ns_(start_ns) {}

  std::int64_t now_ns() noexcept { return now_ns_; }  ///< simulated now, ns
  /// Jumps to max(now, deadline) + the pending wake latency (which is then consumed).
  void sleep_until_ns(std::int64_t deadline_ns) noexcept {
    if (deadline_ns > now_ns_) now_ns_ = deadline_ns;
    now_ns_ += next_wake_latency_ns_;
    next_wake_latency_ns_ = 0;
  }
  /// Moves time forward, e.g. by a cycle's simulated compute time.
  void advance(std::int64_t ns) noexcept { now_ns_ += ns; }
  /// The next sleep wakes this much after its deadline (a scheduler delay).
  void inject_wake_latency(std::int64_t ns) noexcept { next_wake_latency_ns_ = ns; }

 private:
  std::int64_t now_ns_;
  std::int64_t next_wake_latency_ns_ = 0;
};

}  // namespace rt
