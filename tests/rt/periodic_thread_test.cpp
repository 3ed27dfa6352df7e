#include "rt/periodic_thread.hpp"

#include <chrono>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "rt/spsc_queue.hpp"

namespace {

using namespace std::chrono_literals;

rt::ThreadConfig fast_config(std::int64_t period_ns) {
  rt::ThreadConfig c;
  c.name = "rt-test";
  c.loop.period_ns = period_ns;
  c.loop.summary_every = 10;
  c.rt.mode = rt::RtMode::kTry;  // CI machines may refuse SCHED_FIFO; the cycles must still be right
  c.rt.priority = 50;
  c.rt.lock_memory = false;  // keep the test process's memory behaviour ordinary
  return c;
}

// A trivial control cycle: a little arithmetic, a record pushed out through a queue (as status
// leaves the real cycle), and the allocation count of its own thread checked every cycle.
struct CountingCycle {
  struct Record {
    std::uint64_t cycle;
    std::int64_t wake_latency_ns;
  };
  rt::SpscQueue<Record, 1024> out;
  std::uint64_t baseline = 0;
  std::uint64_t allocations_since_first_cycle = 0;
  std::uint64_t cycles = 0;
  std::uint64_t target = 0;
  double acc = 0.0;
  std::atomic<bool> done{false};

  rt::CycleAction on_cycle(const rt::CycleInfo& info) noexcept {
    const std::uint64_t now = testing_support::thread_allocations();
    if (cycles == 0) baseline = now;  // whatever thread start-up allocated is before this
    allocations_since_first_cycle = now - baseline;
    for (int i = 0; i < 100; ++i) acc += std::sqrt(acc + static_cast<double>(i));
    (void)out.try_push(Record{info.cycle, info.wake_latency_ns});
    if (++cycles >= target) {
      done.store(true, std::memory_order_release);
      return rt::CycleAction::kStop;
    }
    return rt::CycleAction::kContinue;
  }
};

TEST(PeriodicThread, DoesNotAllocateOverThousandsOfRealCycles) {
  auto cycle = std::make_unique<CountingCycle>();
  cycle->target = 4000;  // 4 s at 1 ms
  rt::PeriodicThread thread;
  const rt::RtOutcome o = thread.start(fast_config(1'000'000), rt::CycleCallback::bind(*cycle));
  ASSERT_TRUE(o.accepted()) << o.describe();
  std::uint64_t drained = 0;
  CountingCycle::Record r{};
  rt::LoopSummary summary;
  while (thread.running()) {
    while (cycle->out.try_pop(r)) ++drained;
    (void)thread.latest_summary(summary);  // the status thread's read, concurrently with the loop
    std::this_thread::sleep_for(5ms);
  }
  thread.join();
  while (cycle->out.try_pop(r)) ++drained;
  EXPECT_EQ(cycle->cycles, 4000u);
  EXPECT_EQ(cycle->allocations_since_first_cycle, 0u) << o.describe();
  EXPECT_EQ(thread.stats().cycles, 4000u);
  EXPECT_EQ(thread.stats().compute.count(), 4000u);
  EXPECT_GE(drained, 3000u);  // the consumer may have lost a few to a full queue, not most
  ASSERT_TRUE(thread.latest_summary(summary));
  EXPECT_TRUE(summary.finished);
  EXPECT_EQ(summary.cycles, 4000u);
}

struct Ticker {
  std::atomic<std::uint64_t> cycles{0};
  std::atomic<std::int64_t> first_release{0};
  std::atomic<std::int64_t> last_release{0};
  std::atomic<std::int64_t> last_wake{0};
  std::atomic<std::int64_t> worst_offset{0};  // wake_ns - release_ns, must stay in [0, period)
  std::atomic<bool> woke_early{false};
  rt::CycleAction on_cycle(const rt::CycleInfo& info) noexcept {
    if (info.cycle == 0) first_release.store(info.release_ns);
    last_release.store(info.release_ns);
    last_wake.store(info.wake_ns);
    const std::int64_t offset = info.wake_ns - info.release_ns;
    if (offset < 0) woke_early.store(true);
    if (offset > worst_offset.load()) worst_offset.store(offset);
    cycles.fetch_add(1);
    return rt::CycleAction::kContinue;
  }
};

TEST(PeriodicThread, WakesOnAnAbsoluteGridAndStopsWithinAPeriod) {
  constexpr std::int64_t kPeriod = 20'000'000;
  Ticker ticker;
  rt::PeriodicThread thread;
  ASSERT_TRUE(thread.start(fast_config(kPeriod), rt::CycleCallback::bind(ticker)).accepted());
  while (ticker.cycles.load() < 25) std::this_thread::sleep_for(2ms);
  const auto t0 = std::chrono::steady_clock::now();
  thread.stop();
  const auto stop_took = std::chrono::steady_clock::now() - t0;
  const std::uint64_t n = ticker.cycles.load();
  // Absolute deadlines: releases sit exactly on the grid, however late each wake-up was (a stall of
  // the machine skips whole periods, which are counted, never shifts the grid).
  const std::int64_t releases = ticker.last_release.load() - ticker.first_release.load();
  EXPECT_EQ(releases, static_cast<std::int64_t>(n - 1 + thread.stats().missed_periods) * kPeriod);
  EXPECT_FALSE(ticker.woke_early.load());
  EXPECT_LT(ticker.worst_offset.load(), kPeriod);
  // One period plus generous slack for a loaded 2-core machine; a broken stop would hang.
  EXPECT_LT(stop_took, 500ms);
  EXPECT_FALSE(thread.running());
  // Every cycle but those entered straight from an overrun slept and recorded its wake-up latency.
  EXPECT_LE(thread.stats().wake_latency.count(), n);
  EXPECT_GE(thread.stats().wake_latency.count() + thread.stats().overruns, n);
}

TEST(PeriodicThread, StatsAreRefusedWhileRunning) {
  Ticker ticker;
  rt::PeriodicThread thread;
  ASSERT_TRUE(thread.start(fast_config(5'000'000), rt::CycleCallback::bind(ticker)).accepted());
  EXPECT_THROW((void)thread.stats(), std::logic_error);
  EXPECT_THROW(thread.start(fast_config(5'000'000), rt::CycleCallback::bind(ticker)), std::system_error);
  thread.stop();
  EXPECT_NO_THROW((void)thread.stats());
}

}  // namespace
