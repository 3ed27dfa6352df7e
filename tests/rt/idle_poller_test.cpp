#include "rt/idle_poller.hpp"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include "count_cycles.hpp"
#include "rt/periodic_thread.hpp"

namespace {

// The last CPU this thread may run on (the pinned thread's CPU in these tests).
int last_cpu() {
  cpu_set_t set;
  if (pthread_getaffinity_np(pthread_self(), sizeof set, &set) != 0) return 0;
  int cpu = 0;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) cpu = c;
  return cpu;
}

// Fields of /proc/self/task/TID/stat (proc(5)): CPU time in ticks, last CPU, scheduling policy.
struct TaskStat {
  bool ok = false;
  long long cpu_ticks = 0;  // utime + stime
  int processor = -1;
  int policy = -1;
};

TaskStat task_stat(pid_t tid) {
  TaskStat s;
  std::ifstream in("/proc/self/task/" + std::to_string(tid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t close = text.rfind(')');  // the name may hold spaces; fields follow its ')'
  if (close == std::string::npos) return s;
  std::istringstream fields(text.substr(close + 2));
  std::string f;
  for (int field = 3; fields >> f; ++field) {
    if (field == 14 || field == 15) s.cpu_ticks += std::stoll(f);
    if (field == 39) s.processor = std::stoi(f);
    if (field == 41) {
      s.policy = std::stoi(f);
      s.ok = true;
      break;
    }
  }
  return s;
}

int threads_named(const std::string& name) {
  int n = 0;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream comm(task.path() / "comm");
    std::string c;
    std::getline(comm, c);
    if (c == name) ++n;
  }
  return n;
}

TEST(IdlePoller, SpinsOnItsCpuAtIdlePriorityUntilDestroyed) {
  const int cpu = last_cpu();
  pid_t tid = 0;
  {
    const rt::IdlePoller poller(cpu);
    ASSERT_EQ(poller.item().state, rt::RtState::kObtained) << poller.item().reason;
    EXPECT_EQ(poller.item().request, "idle poll on cpu " + std::to_string(cpu));
    tid = poller.tid();
    ASSERT_GT(tid, 0);
    // It spins, so it gathers CPU time; on a busy machine SCHED_IDLE gets only the leftovers,
    // hence a deadline generous enough for a fully loaded CI host.
    const TaskStat first = task_stat(tid);
    ASSERT_TRUE(first.ok);
    TaskStat now = first;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (now.cpu_ticks < first.cpu_ticks + 2 && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      now = task_stat(tid);
    }
    EXPECT_GE(now.cpu_ticks, first.cpu_ticks + 2) << "the poller did not run";
    EXPECT_EQ(now.policy, SCHED_IDLE);
    EXPECT_EQ(now.processor, cpu);
    EXPECT_EQ(threads_named("valved-idlepoll"), 1);
  }
  EXPECT_FALSE(std::filesystem::exists("/proc/self/task/" + std::to_string(tid))) << "not joined";
}

TEST(IdlePoller, WithoutAUsableCpuIsRefusedWithTheReason) {
  const rt::IdlePoller none(-1);
  EXPECT_EQ(none.item().state, rt::RtState::kRefused);
  EXPECT_EQ(none.item().error, EINVAL);
  EXPECT_NE(none.item().reason.find("needs rt.cpu >= 0"), std::string::npos) << none.item().reason;
  EXPECT_EQ(none.tid(), 0);

  const rt::IdlePoller absent(1000);
  EXPECT_EQ(absent.item().state, rt::RtState::kRefused);
  EXPECT_EQ(threads_named("valved-idlepoll"), 0);
  rt::RtOutcome o;
  o.idle_poll = absent.item();
  EXPECT_FALSE(o.complete());
  EXPECT_NE(o.describe().find("idle poll on cpu 1000 refused: "), std::string::npos) << o.describe();
}

using rt_test::CountCycles;

rt::ThreadConfig polled(int cpu, rt::RtMode mode) {
  rt::ThreadConfig c;
  c.loop.period_ns = 2'000'000;
  c.rt.mode = mode;
  c.rt.priority = 0;  // no privilege needed: the poller is what is tested
  c.rt.lock_memory = false;
  c.rt.cpu = cpu;
  c.rt.idle_poll = true;
  return c;
}

TEST(PeriodicThread, WithIdlePollKeepsItsCpuAwakeFromStartUntilStopped) {
  const int cpu = last_cpu();
  CountCycles counter;
  rt::PeriodicThread thread;
  const rt::RtOutcome o = thread.start(polled(cpu, rt::RtMode::kTry), rt::CycleCallback::bind(counter));
  EXPECT_EQ(o.idle_poll.state, rt::RtState::kObtained) << o.describe();
  EXPECT_NE(o.describe().find("idle poll on cpu " + std::to_string(cpu) + " obtained"), std::string::npos)
      << o.describe();
  EXPECT_EQ(threads_named("valved-idlepoll"), 1);
  while (counter.cycles.load() < 5) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  thread.stop();
  EXPECT_EQ(threads_named("valved-idlepoll"), 0);
}

TEST(PeriodicThread, EnforceModeDoesNotRunWhenTheIdlePollIsRefused) {
  CountCycles counter;
  rt::PeriodicThread thread;
  const rt::RtOutcome o = thread.start(polled(-1, rt::RtMode::kEnforce), rt::CycleCallback::bind(counter));
  EXPECT_EQ(o.idle_poll.state, rt::RtState::kRefused);
  EXPECT_FALSE(o.accepted());
  EXPECT_FALSE(thread.running());
  EXPECT_EQ(counter.cycles.load(), 0);
  EXPECT_EQ(threads_named("valved-idlepoll"), 0);
}

}  // namespace
