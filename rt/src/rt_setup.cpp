#include "rt/rt_setup.hpp"

#include <cerrno>
#include <cstring>

#include <alloca.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include "refusal.hpp"

namespace rt {

namespace {

using detail::refuse;

// Writes `bytes` of stack below the caller so those pages are mapped (and, after mlockall, locked)
// before the first cycle; the asm barrier keeps the compiler from dropping the dead writes.
[[gnu::noinline]] void touch_stack(std::size_t bytes) {
  auto* p = static_cast<unsigned char*>(alloca(bytes));
  std::memset(p, 0, bytes);
  asm volatile("" : : "r"(p) : "memory");
}

void append(std::string& out, const RtItem& item) {
  if (item.state == RtState::kNotRequested) return;
  if (!out.empty()) out += "; ";
  out += item.request;
  if (item.state == RtState::kObtained) {
    out += " obtained";
  } else {
    out += " refused: " + item.reason;
  }
}

}  // namespace

bool parse_rt_mode(std::string_view text, RtMode& out) noexcept {
  if (text == "try") {
    out = RtMode::kTry;
    return true;
  }
  if (text == "enforce") {
    out = RtMode::kEnforce;
    return true;
  }
  return false;
}

const char* to_string(RtMode mode) noexcept {
  return mode == RtMode::kEnforce ? "enforce" : "try";
}

bool RtOutcome::complete() const noexcept {
  return !scheduling.refused() && !affinity.refused() && !memory_lock.refused() &&
         !stack_prefault.refused() && !isolation.refused() && !idle_poll.refused();
}

std::string RtOutcome::describe() const {
  std::string items;
  append(items, scheduling);
  append(items, affinity);
  append(items, memory_lock);
  append(items, stack_prefault);
  append(items, isolation);
  append(items, idle_poll);
  if (items.empty()) items = "nothing requested";
  return std::string("rt(") + to_string(mode) + "): " + items;
}

CpuExclusion::CpuExclusion(int cpu) : thread_(pthread_self()) {
  item_.request = "other threads off cpu " + std::to_string(cpu);
  CPU_ZERO(&previous_);
  int rc = pthread_getaffinity_np(thread_, sizeof previous_, &previous_);
  if (rc != 0) {
    refuse(item_, rc, "pthread_getaffinity_np");
    return;
  }
  if (cpu < 0 || cpu >= CPU_SETSIZE || !CPU_ISSET(cpu, &previous_)) {
    refuse(item_, EINVAL, "not a CPU this thread may run on");
    return;
  }
  cpu_set_t others = previous_;
  CPU_CLR(cpu, &others);
  if (CPU_COUNT(&others) == 0) {
    refuse(item_, EINVAL, "the only CPU this thread may run on");
    return;
  }
  rc = pthread_setaffinity_np(thread_, sizeof others, &others);
  if (rc != 0) {
    refuse(item_, rc, "pthread_setaffinity_np");
    return;
  }
  item_.state = RtState::kObtained;
}

CpuExclusion::~CpuExclusion() {
  if (item_.state == RtState::kObtained) (void)pthread_setaffinity_np(thread_, sizeof previous_, &previous_);
}

RtOutcome RtSetup::apply_to_current_thread() const {
  RtOutcome o;
  o.mode = policy_.mode;

  // Memory first: locking after the priority is raised would page-fault at RT priority.
  if (policy_.lock_memory) {
    o.memory_lock.request = "mlockall";
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      o.memory_lock.state = RtState::kObtained;
    } else {
      refuse(o.memory_lock, errno, "needs CAP_IPC_LOCK or LimitMEMLOCK=infinity");
    }
  }

  if (policy_.cpu >= 0) {
    o.affinity.request = "cpu " + std::to_string(policy_.cpu);
    const long online = sysconf(_SC_NPROCESSORS_ONLN);
    if (policy_.cpu >= CPU_SETSIZE) {
      refuse(o.affinity, EINVAL, "beyond CPU_SETSIZE");
    } else {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(policy_.cpu, &set);
      const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
      if (rc == 0) {
        o.affinity.state = RtState::kObtained;
      } else {
        const std::string hint = "CPUs online: " + std::to_string(online);
        refuse(o.affinity, rc, hint.c_str());
      }
    }
  }

  if (policy_.priority > 0) {
    o.scheduling.request = "SCHED_FIFO priority " + std::to_string(policy_.priority);
    const int lo = sched_get_priority_min(SCHED_FIFO);
    const int hi = sched_get_priority_max(SCHED_FIFO);
    if (policy_.priority < lo || policy_.priority > hi) {
      const std::string hint = "valid " + std::to_string(lo) + ".." + std::to_string(hi);
      refuse(o.scheduling, EINVAL, hint.c_str());
    } else {
      sched_param param{};
      param.sched_priority = policy_.priority;
      const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
      if (rc == 0) {
        o.scheduling.state = RtState::kObtained;
      } else {
        refuse(o.scheduling, rc, "needs CAP_SYS_NICE or LimitRTPRIO >= the priority");
      }
    }
  }

  if (policy_.prefault_stack_bytes > 0) {
    o.stack_prefault.request = "stack " + std::to_string(policy_.prefault_stack_bytes) + " B prefault";
    touch_stack(policy_.prefault_stack_bytes);
    o.stack_prefault.state = RtState::kObtained;
  }
  return o;
}

}  // namespace rt
