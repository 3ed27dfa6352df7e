#include "daemon/drivers/planner_thread.hpp"

#include <chrono>

#include <pthread.h>
#include <sched.h>

namespace valved {

namespace {

// How often an idle planner looks for work: a request waits at most this long before it is
// solved, well inside the 20 ms period, and an idle planner costs 500 wake-ups a second.
constexpr std::chrono::microseconds kIdlePoll{2000};

}  // namespace

PlannerThread::PlannerThread(const kinematics::Arm& left, const kinematics::Arm& right,
                             const fsm::CoreParams& params)
    : planner_(left, right, params) {}

PlannerThread::~PlannerThread() {
  stop();
}

void PlannerThread::start(int avoid_cpu) {
  if (thread_.joinable()) return;
  stop_.store(false, std::memory_order_relaxed);
  thread_ = std::thread([this] { loop(); });
  cpu_set_t set;
  if (avoid_cpu >= 0 && avoid_cpu < CPU_SETSIZE &&
      pthread_getaffinity_np(thread_.native_handle(), sizeof set, &set) == 0 && CPU_COUNT(&set) > 1) {
    // Best effort: on one CPU, or where affinity is refused, it shares the CPU at normal priority.
    CPU_CLR(avoid_cpu, &set);
    if (CPU_COUNT(&set) > 0) pthread_setaffinity_np(thread_.native_handle(), sizeof set, &set);
  }
}

void PlannerThread::stop() noexcept {
  if (!thread_.joinable()) return;
  stop_.store(true, std::memory_order_relaxed);
  thread_.join();
}

bool PlannerThread::post(const fsm::PlanRequest& request) noexcept {
  if (!requests_.try_push(request)) return false;
  posted_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

bool PlannerThread::take(fsm::PlanChannel channel, std::uint32_t id, fsm::PlanAnswer& out) noexcept {
  std::uint64_t seq = 0;
  const fsm::PlanAnswer& a = answers_[static_cast<int>(channel)].peek(&seq).value;
  if (seq == 0 || id == 0 || a.id != id) return false;
  out = a;
  return true;
}

void PlannerThread::loop() noexcept {
  fsm::PlanRequest request;
  while (!stop_.load(std::memory_order_relaxed)) {
    if (!requests_.try_pop(request)) {
      std::this_thread::sleep_for(kIdlePoll);
      continue;
    }
    const fsm::PlanAnswer answer = planner_.solve(request);
    answers_[static_cast<int>(fsm::channel_of(request.kind))].write(answer);
    answered_.fetch_add(1, std::memory_order_release);
  }
}

}  // namespace valved
