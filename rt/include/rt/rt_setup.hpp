#pragma once
/// The one place where a thread asks for real time: SCHED_FIFO priority, CPU affinity, locked
/// memory and a prefaulted stack, each obtained or refused with the reason, under a policy that
/// either enforces all of it or merely tries.

#include <cstddef>
#include <string>
#include <string_view>

#include <pthread.h>
#include <sched.h>

namespace rt {

/// enforce: a refusal stops the thread before its first cycle; try: it is reported and the
/// thread runs with what it got (development machines, CI).
enum class RtMode { kTry, kEnforce };

/// "try" / "enforce" -> RtMode; false on anything else (out untouched).
bool parse_rt_mode(std::string_view text, RtMode& out) noexcept;
/// RtMode -> "try" / "enforce".
const char* to_string(RtMode mode) noexcept;

/// What a real-time thread asks for.
struct RtPolicy {
  RtMode mode = RtMode::kTry;                    ///< enforce or try
  int priority = 80;                             ///< SCHED_FIFO priority 1..99; 0: stay SCHED_OTHER
  int cpu = -1;                                  ///< CPU to pin to; -1: no pinning
  bool lock_memory = true;                       ///< mlockall(MCL_CURRENT | MCL_FUTURE), whole process
  std::size_t prefault_stack_bytes = 64 * 1024;  ///< stack touched up front so a cycle never faults
  bool idle_poll = false;                        ///< keep `cpu` from halting between cycles (IdlePoller)
};

/// The fate of one request.
enum class RtState { kNotRequested, kObtained, kRefused };

/// One item of an RtOutcome: what was asked, what happened, and why if refused.
struct RtItem {
  RtState state = RtState::kNotRequested;  ///< not requested, obtained or refused
  int error = 0;                           ///< errno of the refusal (0 otherwise)
  std::string request;                     ///< e.g. "SCHED_FIFO priority 80"
  std::string reason;                      ///< strerror text and a hint when refused

  bool refused() const noexcept { return state == RtState::kRefused; }
};

/// What RtSetup obtained for a thread. Printable in status.
struct RtOutcome {
  RtMode mode = RtMode::kTry;
  RtItem scheduling;      ///< SCHED_FIFO priority
  RtItem affinity;        ///< CPU pinning
  RtItem memory_lock;     ///< mlockall
  RtItem stack_prefault;  ///< stack touched
  RtItem isolation;       ///< the process's other threads kept off the CPU (CpuExclusion), if asked
  RtItem idle_poll;       ///< the CPU kept from halting between cycles (IdlePoller), if asked

  /// Nothing requested was refused.
  bool complete() const noexcept;
  /// The thread may run: mode is try, or everything was obtained.
  bool accepted() const noexcept { return mode == RtMode::kTry || complete(); }
  /// One line, e.g. "rt(try): SCHED_FIFO priority 80 obtained; cpu 1 refused: Invalid argument
  /// (no such CPU online); mlockall obtained; stack 65536 B prefaulted".
  std::string describe() const;
};

/// Keeps the calling thread, and every thread it creates while this lives, off one CPU: the thread
/// that starts a process's other threads makes one before starting them, so that the rt thread
/// pinned to that CPU by RtSetup has it (and the core's caches between two cycles) to itself among
/// them. Restores the creating thread's CPUs on destruction. Set-up time only. Refused, as a value,
/// when the CPU is not one the thread may run on, or is the only one.
class CpuExclusion {
 public:
  explicit CpuExclusion(int cpu);
  ~CpuExclusion();
  CpuExclusion(const CpuExclusion&) = delete;
  CpuExclusion& operator=(const CpuExclusion&) = delete;

  const RtItem& item() const noexcept { return item_; }  ///< obtained, or refused and why

 private:
  RtItem item_;
  pthread_t thread_;
  cpu_set_t previous_;
};

/// Applies an RtPolicy to the calling thread (and mlockall to the process). Set-up time only: it
/// allocates the outcome's strings. Never throws for a refusal: refusals are values.
class RtSetup {
 public:
  explicit RtSetup(const RtPolicy& policy) : policy_(policy) {}

  /// Locks memory, pins, raises the priority, prefaults the stack, in that order; reports each.
  RtOutcome apply_to_current_thread() const;

  const RtPolicy& policy() const noexcept { return policy_; }  ///< what is asked

 private:
  RtPolicy policy_;
};

}  // namespace rt
