#include "rt/idle_poller.hpp"

#include <cerrno>
#include <string>
#include <system_error>

#include <sched.h>
#include <unistd.h>

#include "refusal.hpp"

namespace rt {

namespace {
// The spin-wait hint, so a hyperthread sibling keeps its share of the core.
inline void spin_hint() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}
}  // namespace

IdlePoller::IdlePoller(int cpu) : cpu_(cpu) {
  item_.request = "idle poll on cpu " + std::to_string(cpu);
  if (cpu < 0 || cpu >= CPU_SETSIZE) {
    detail::refuse(item_, EINVAL, cpu < 0 ? "needs rt.cpu >= 0: a CPU to keep awake" : "beyond CPU_SETSIZE");
    return;
  }
  // A small stack: the loop has no frame to speak of (mlockall would lock a default 8 MiB one).
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  int rc = pthread_attr_setstacksize(&attr, 64 * 1024);
  if (rc == 0) rc = pthread_create(&thread_, &attr, &IdlePoller::entry, this);
  pthread_attr_destroy(&attr);
  if (rc != 0) {
    detail::refuse(item_, rc, "pthread_create");
    return;
  }
  joinable_ = true;
  pthread_setname_np(thread_, "valved-idlepoll");
  phase_.wait(0, std::memory_order_acquire);
  // A refused poller leaves no thread behind: the caller sees the refusal and nothing running.
  if (item_.state != RtState::kObtained) {
    pthread_join(thread_, nullptr);
    joinable_ = false;
  }
}

IdlePoller::~IdlePoller() {
  stop_.store(true, std::memory_order_relaxed);
  if (joinable_) pthread_join(thread_, nullptr);
}

void* IdlePoller::entry(void* self) noexcept {
  static_cast<IdlePoller*>(self)->body();
  return nullptr;
}

void IdlePoller::body() noexcept {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu_, &set);
  int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  if (rc != 0) {
    detail::refuse(item_, rc, "no such CPU online, or not in this process's cpuset");
  } else {
    const sched_param param{};
    rc = pthread_setschedparam(pthread_self(), SCHED_IDLE, &param);
    if (rc != 0) {
      detail::refuse(item_, rc, "SCHED_IDLE");
    } else {
      item_.state = RtState::kObtained;
      tid_ = gettid();
    }
  }
  const bool spin = item_.state == RtState::kObtained;
  phase_.store(1, std::memory_order_release);
  phase_.notify_all();
  if (!spin) return;
  while (!stop_.load(std::memory_order_relaxed)) spin_hint();
}

}  // namespace rt
