#pragma once
/// valved::DaemonClock: the one clock every part of the running daemon stamps with (joint
/// readings, frame capture times, control ticks), in seconds since the daemon started. With the
/// simulator and backend.time_scale > 1 it runs faster than the wall clock (tests only), so the
/// control core still sees its nominal period. CLOCK_MONOTONIC underneath, like rt::PeriodicThread.

#include <cstdint>
#include <ctime>

namespace valved {

class DaemonClock {
 public:
  /// Starts now; time_scale > 0 simulated seconds per wall second.
  explicit DaemonClock(double time_scale = 1.0) noexcept : scale_(time_scale), origin_ns_(monotonic_ns()) {}

  /// Daemon time now [s]. RT-safe.
  double now() const noexcept { return at(monotonic_ns()); }
  /// Daemon time [s] of a CLOCK_MONOTONIC instant [ns]. RT-safe.
  double at(std::int64_t monotonic_ns) const noexcept {
    return 1e-9 * static_cast<double>(monotonic_ns - origin_ns_) * scale_;
  }
  /// The CLOCK_MONOTONIC instant [ns] of daemon time t [s]. RT-safe.
  std::int64_t monotonic_at(double t) const noexcept {
    return origin_ns_ + static_cast<std::int64_t>(t / scale_ * 1e9);
  }
  /// Wall nanoseconds of a daemon-time interval [s] (how periods become thread periods).
  std::int64_t wall_ns(double interval_s) const noexcept {
    return static_cast<std::int64_t>(interval_s / scale_ * 1e9);
  }
  double time_scale() const noexcept { return scale_; }

  /// CLOCK_MONOTONIC [ns]. RT-safe.
  static std::int64_t monotonic_ns() noexcept {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  }
  /// CLOCK_REALTIME [ns], for stamps that leave the process. RT-safe.
  static std::int64_t realtime_ns() noexcept {
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  }

 private:
  double scale_;
  std::int64_t origin_ns_;
};

}  // namespace valved
