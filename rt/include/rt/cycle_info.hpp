#pragma once
/// What a periodic loop tells its callback each cycle, and the callback type itself (a plain
/// function pointer and a context: no std::function, nothing that can allocate).

#include <cstdint>

namespace rt {

/// Timing of one cycle, handed to the callback. Times are the loop clock's ns (CLOCK_MONOTONIC for
/// a PeriodicThread). A late cycle (missed_periods > 0 or previous_overrun) is an event for the
/// control core to handle (hold or ramp the command to zero), never an error of the loop.
struct CycleInfo {
  std::uint64_t cycle = 0;             ///< cycles run before this one
  std::int64_t period_ns = 0;          ///< nominal period
  std::int64_t release_ns = 0;         ///< the release time this cycle stands for (on the period grid)
  std::int64_t wake_ns = 0;            ///< when the thread actually woke
  std::int64_t wake_latency_ns = 0;    ///< wake_ns - release_ns (>= 0; < period_ns)
  std::int64_t dt_ns = 0;              ///< wake_ns minus the previous cycle's wake_ns (0 on cycle 0)
  std::uint32_t missed_periods = 0;    ///< releases that passed with no cycle run since the last one
  bool previous_overrun = false;       ///< the previous cycle's compute ran past this cycle's release
  std::uint32_t consecutive_late = 0;  ///< cycles in a row, this one included, that were late
  bool overrun_fault = false;          ///< consecutive_late exceeds LoopConfig::max_consecutive_late

  /// True when a deadline was missed before this cycle (by compute or by a late wake-up).
  bool late() const noexcept { return missed_periods > 0 || previous_overrun; }
};

/// What the callback asks of the loop after a cycle.
enum class CycleAction : std::uint8_t {
  kContinue,  ///< run the next cycle
  kStop,      ///< leave the loop now (e.g. after commanding zero velocity on shutdown)
};

/// The per-cycle function of a periodic loop: a function pointer plus the object it works on.
/// Must be noexcept and RT-safe (no allocation, lock, print or file write).
struct CycleCallback {
  using Function = CycleAction (*)(void* context, const CycleInfo& info) noexcept;

  Function function = nullptr;  ///< called once per cycle on the loop's thread
  void* context = nullptr;      ///< passed back to function

  /// Runs one cycle. RT-safe if function is.
  CycleAction operator()(const CycleInfo& info) const noexcept { return function(context, info); }

  /// A callback calling `object.on_cycle(info)`, which must be noexcept and return CycleAction.
  template <class T>
  static CycleCallback bind(T& object) noexcept {
    static_assert(noexcept(object.on_cycle(CycleInfo{})), "on_cycle must be noexcept");
    return CycleCallback{[](void* c, const CycleInfo& info) noexcept -> CycleAction {
                           return static_cast<T*>(c)->on_cycle(info);
                         },
                         &object};
  }
};

}  // namespace rt
