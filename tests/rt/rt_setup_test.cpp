#include "rt/rt_setup.hpp"

#include <cerrno>
#include <chrono>
#include <thread>

#include <gtest/gtest.h>
#include <sched.h>

#include "count_cycles.hpp"
#include "rt/periodic_thread.hpp"

namespace {

rt::RtPolicy nothing() {
  rt::RtPolicy p;
  p.priority = 0;
  p.cpu = -1;
  p.lock_memory = false;
  p.prefault_stack_bytes = 0;
  return p;
}

TEST(RtSetup, ParsesTheConfigSwitch) {
  rt::RtMode m = rt::RtMode::kTry;
  EXPECT_TRUE(rt::parse_rt_mode("enforce", m));
  EXPECT_EQ(m, rt::RtMode::kEnforce);
  EXPECT_TRUE(rt::parse_rt_mode("try", m));
  EXPECT_EQ(m, rt::RtMode::kTry);
  EXPECT_FALSE(rt::parse_rt_mode("maybe", m));
  EXPECT_EQ(m, rt::RtMode::kTry);
  EXPECT_STREQ(rt::to_string(rt::RtMode::kEnforce), "enforce");
}

TEST(RtSetup, NothingRequestedIsComplete) {
  const rt::RtOutcome o = rt::RtSetup(nothing()).apply_to_current_thread();
  EXPECT_TRUE(o.complete());
  EXPECT_EQ(o.scheduling.state, rt::RtState::kNotRequested);
  EXPECT_EQ(o.describe(), "rt(try): nothing requested");
}

TEST(RtSetup, AnAbsentCpuIsRefusedWithTheReason) {
  rt::RtPolicy p = nothing();
  p.cpu = 1000;  // CPU_SETSIZE is 1024; no test machine has a thousand CPUs online
  const rt::RtOutcome o = rt::RtSetup(p).apply_to_current_thread();
  EXPECT_EQ(o.affinity.state, rt::RtState::kRefused);
  EXPECT_EQ(o.affinity.error, EINVAL);
  EXPECT_FALSE(o.complete());
  EXPECT_TRUE(o.accepted());  // try mode runs with what it got
  const std::string text = o.describe();
  EXPECT_NE(text.find("cpu 1000 refused: "), std::string::npos) << text;
  EXPECT_NE(text.find("CPUs online"), std::string::npos) << text;
}

TEST(RtSetup, AnOutOfRangePriorityIsRefusedNotClamped) {
  rt::RtPolicy p = nothing();
  p.priority = 100;
  const rt::RtOutcome o = rt::RtSetup(p).apply_to_current_thread();
  EXPECT_EQ(o.scheduling.state, rt::RtState::kRefused);
  EXPECT_EQ(o.scheduling.error, EINVAL);
  EXPECT_NE(o.scheduling.reason.find("1..99"), std::string::npos) << o.scheduling.reason;
}

TEST(RtSetup, ValidRequestsAreObtainedOrRefusedForPermission) {
  rt::RtPolicy p = nothing();
  p.priority = 10;
  cpu_set_t allowed;
  ASSERT_EQ(sched_getaffinity(0, sizeof allowed, &allowed), 0);
  p.cpu = 0;
  while (!CPU_ISSET(p.cpu, &allowed)) ++p.cpu;  // a CPU this process may run on
  p.prefault_stack_bytes = 32 * 1024;
  rt::RtOutcome o;
  std::thread t([&] { o = rt::RtSetup(p).apply_to_current_thread(); });  // not to demote this thread
  t.join();
  EXPECT_EQ(o.affinity.state, rt::RtState::kObtained) << o.describe();
  EXPECT_EQ(o.stack_prefault.state, rt::RtState::kObtained);
  if (o.scheduling.refused()) {
    EXPECT_EQ(o.scheduling.error, EPERM) << o.describe();  // unprivileged: the only acceptable refusal
    EXPECT_NE(o.scheduling.reason.find("CAP_SYS_NICE"), std::string::npos);
  } else {
    EXPECT_EQ(o.scheduling.state, rt::RtState::kObtained);
    EXPECT_NE(o.describe().find("SCHED_FIFO priority 10 obtained"), std::string::npos) << o.describe();
  }
}

TEST(CpuExclusion, ThreadsStartedUnderItStayOffTheCpuUntilItEnds) {
  // On a thread of its own, so this one's CPUs stay as they are whatever happens.
  std::thread([] {
    cpu_set_t before;
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof before, &before), 0);
    int cpu = 0;
    while (!CPU_ISSET(cpu, &before)) ++cpu;
    {
      const rt::CpuExclusion exclusion(cpu);
      if (CPU_COUNT(&before) < 2) {
        EXPECT_EQ(exclusion.item().state, rt::RtState::kRefused);
        EXPECT_NE(exclusion.item().reason.find("the only CPU"), std::string::npos) << exclusion.item().reason;
        return;
      }
      ASSERT_EQ(exclusion.item().state, rt::RtState::kObtained) << exclusion.item().reason;
      cpu_set_t child{};
      std::thread([&] { (void)pthread_getaffinity_np(pthread_self(), sizeof child, &child); }).join();
      EXPECT_FALSE(CPU_ISSET(cpu, &child));
      EXPECT_EQ(CPU_COUNT(&child), CPU_COUNT(&before) - 1);
    }
    cpu_set_t after;
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof after, &after), 0);
    EXPECT_TRUE(CPU_EQUAL(&before, &after));
  }).join();
}

TEST(CpuExclusion, ACpuTheThreadMayNotUseIsRefusedWithTheReason) {
  const rt::CpuExclusion exclusion(1000);
  EXPECT_EQ(exclusion.item().state, rt::RtState::kRefused);
  EXPECT_EQ(exclusion.item().error, EINVAL);
  rt::RtOutcome o;
  o.isolation = exclusion.item();
  EXPECT_FALSE(o.complete());
  EXPECT_NE(o.describe().find("other threads off cpu 1000 refused: "), std::string::npos) << o.describe();
}

using rt_test::CountCycles;

TEST(PeriodicThread, EnforceModeRefusesToRunWithoutWhatItAsked) {
  rt::ThreadConfig c;
  c.rt = nothing();
  c.rt.mode = rt::RtMode::kEnforce;
  c.rt.cpu = 1000;
  c.loop.period_ns = 1'000'000;
  CountCycles counter;
  rt::PeriodicThread thread;
  const rt::RtOutcome o = thread.start(c, rt::CycleCallback::bind(counter));
  EXPECT_FALSE(o.accepted());
  EXPECT_EQ(o.affinity.error, EINVAL);
  EXPECT_FALSE(thread.running());
  EXPECT_EQ(counter.cycles.load(), 0);
  EXPECT_EQ(thread.stats().cycles, 0u);
}

TEST(PeriodicThread, TryModeRunsDespiteARefusal) {
  rt::ThreadConfig c;
  c.rt = nothing();
  c.rt.cpu = 1000;
  c.loop.period_ns = 1'000'000;
  CountCycles counter;
  rt::PeriodicThread thread;
  const rt::RtOutcome o = thread.start(c, rt::CycleCallback::bind(counter));
  EXPECT_TRUE(o.accepted());
  EXPECT_TRUE(o.affinity.refused());
  while (counter.cycles.load() < 5) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  thread.stop();
  EXPECT_FALSE(thread.running());
  EXPECT_GE(thread.stats().cycles, 5u);
}

TEST(PeriodicThread, RejectsAStackTooSmallForThePrefault) {
  rt::ThreadConfig c;
  c.rt = nothing();
  c.rt.prefault_stack_bytes = 1 << 20;
  c.stack_bytes = 1 << 20;
  CountCycles counter;
  rt::PeriodicThread thread;
  EXPECT_THROW(thread.start(c, rt::CycleCallback::bind(counter)), std::invalid_argument);
  EXPECT_FALSE(thread.running());
}

}  // namespace
