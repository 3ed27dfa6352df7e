#include "rt/periodic_loop.hpp"

#include <vector>

#include <gtest/gtest.h>

#include "rt/clock.hpp"

namespace {

constexpr std::int64_t kPeriod = 20'000'000;  // 20 ms

rt::LoopConfig config(std::uint32_t max_late = 3) {
  rt::LoopConfig c;
  c.period_ns = kPeriod;
  c.max_consecutive_late = max_late;
  c.summary_every = 1;
  return c;
}

// Runs one cycle on the simulated clock: wake, `compute_ns` of work, end.
rt::CycleInfo cycle(rt::PeriodicLoop<rt::SimulatedClock>& loop, rt::SimulatedClock& clock,
                    std::int64_t compute_ns) {
  const rt::CycleInfo info = loop.wait_next();
  clock.advance(compute_ns);
  loop.finish_cycle();
  return info;
}

TEST(PeriodicLoop, ReleasesOnAnAbsoluteGridDespiteWakeLatency) {
  rt::SimulatedClock clock(1'000);
  rt::PeriodicLoop loop(clock, config());
  loop.start_at(kPeriod);
  for (int k = 0; k < 10; ++k) {
    clock.inject_wake_latency(k * 100'000);  // up to 0.9 ms late, never a whole period
    const rt::CycleInfo info = cycle(loop, clock, 3'000'000);
    EXPECT_EQ(info.cycle, static_cast<std::uint64_t>(k));
    EXPECT_EQ(info.release_ns, (k + 1) * kPeriod);  // lateness does not drift the grid
    EXPECT_EQ(info.wake_latency_ns, k * 100'000);
    EXPECT_EQ(info.missed_periods, 0u);
    EXPECT_FALSE(info.late());
  }
  const rt::LoopStats& s = loop.stats();
  EXPECT_EQ(s.cycles, 10u);
  EXPECT_EQ(s.wake_latency.count(), 10u);
  EXPECT_EQ(s.wake_latency.max(), 900'000);
  EXPECT_EQ(s.compute.max(), 3'000'000);
  EXPECT_EQ(s.overruns, 0u);
  EXPECT_EQ(s.missed_periods, 0u);
}

TEST(PeriodicLoop, ComputePastTheNextReleaseIsAnOverrunReportedToTheNextCycle) {
  rt::SimulatedClock clock;
  rt::PeriodicLoop loop(clock, config());
  loop.start_at(kPeriod);
  EXPECT_FALSE(cycle(loop, clock, 25'000'000).late());  // ends 5 ms into the next period
  const rt::CycleInfo next = cycle(loop, clock, 1'000'000);
  EXPECT_TRUE(next.previous_overrun);
  EXPECT_EQ(next.missed_periods, 0u);
  EXPECT_EQ(next.release_ns, 2 * kPeriod);
  EXPECT_EQ(next.wake_latency_ns, 5'000'000);
  EXPECT_TRUE(next.late());
  const rt::CycleInfo after = cycle(loop, clock, 1'000'000);
  EXPECT_FALSE(after.late());
  EXPECT_EQ(after.release_ns, 3 * kPeriod);
  EXPECT_EQ(loop.stats().overruns, 1u);
  // The cycle entered from the overrun never slept: its delay is not scheduler latency.
  EXPECT_EQ(loop.stats().wake_latency.count(), 2u);
  EXPECT_EQ(loop.stats().wake_latency.max(), 0);
}

TEST(PeriodicLoop, ALongStallSkipsTheMissedReleasesAndCountsThem) {
  rt::SimulatedClock clock;
  rt::PeriodicLoop loop(clock, config());
  loop.start_at(kPeriod);
  cycle(loop, clock, 1'000'000);
  clock.inject_wake_latency(3 * kPeriod + 4'000'000);  // the thread was not scheduled for 64 ms
  const rt::CycleInfo info = cycle(loop, clock, 1'000'000);
  EXPECT_EQ(info.missed_periods, 3u);
  EXPECT_EQ(info.release_ns, 5 * kPeriod);  // the newest release, not the one it slept for
  EXPECT_EQ(info.wake_latency_ns, 4'000'000);
  EXPECT_EQ(info.dt_ns, 4 * kPeriod + 4'000'000);
  EXPECT_TRUE(info.late());
  const rt::CycleInfo next = cycle(loop, clock, 1'000'000);
  EXPECT_EQ(next.release_ns, 6 * kPeriod);
  EXPECT_EQ(next.missed_periods, 0u);
  EXPECT_EQ(loop.stats().missed_periods, 3u);
  EXPECT_EQ(loop.stats().wake_latency.max(), 3 * kPeriod + 4'000'000);  // raw lateness, as cyclictest
}

TEST(PeriodicLoop, AnOverrunOfSeveralPeriodsAlsoCountsMissedPeriods) {
  rt::SimulatedClock clock;
  rt::PeriodicLoop loop(clock, config());
  loop.start_at(kPeriod);
  cycle(loop, clock, 45'000'000);  // 2.25 periods of compute
  const rt::CycleInfo info = cycle(loop, clock, 1'000'000);
  EXPECT_TRUE(info.previous_overrun);
  EXPECT_EQ(info.missed_periods, 1u);
  EXPECT_EQ(info.release_ns, 3 * kPeriod);
}

TEST(PeriodicLoop, RepeatedLateCyclesBeyondTheLimitRaiseTheFaultAndOnTimeOnesResetTheRun) {
  rt::SimulatedClock clock;
  rt::PeriodicLoop loop(clock, config(/*max_late=*/2));
  loop.start_at(kPeriod);
  cycle(loop, clock, 25'000'000);
  EXPECT_EQ(cycle(loop, clock, 25'000'000).consecutive_late, 1u);
  const rt::CycleInfo second = cycle(loop, clock, 1'000'000);
  EXPECT_EQ(second.consecutive_late, 2u);
  EXPECT_FALSE(second.overrun_fault);
  const rt::CycleInfo recovered = cycle(loop, clock, 25'000'000);  // previous cycle was on time
  EXPECT_FALSE(recovered.late());
  EXPECT_EQ(recovered.consecutive_late, 0u);
  cycle(loop, clock, 25'000'000);
  cycle(loop, clock, 25'000'000);
  const rt::CycleInfo third = cycle(loop, clock, 1'000'000);
  EXPECT_EQ(third.consecutive_late, 3u);
  EXPECT_TRUE(third.overrun_fault);
  EXPECT_TRUE(loop.stats().overrun_fault);
  EXPECT_EQ(loop.stats().longest_late_run, 3u);
  EXPECT_FALSE(cycle(loop, clock, 1'000'000).overrun_fault);  // per cycle; the stats latch it
  EXPECT_TRUE(loop.stats().overrun_fault);
}

struct Recorder {
  rt::SimulatedClock* clock = nullptr;
  std::vector<rt::CycleInfo> seen;
  std::uint64_t stop_after = 0;
  rt::CycleAction on_cycle(const rt::CycleInfo& info) noexcept {
    seen.push_back(info);
    clock->advance(2'000'000);
    return seen.size() >= stop_after ? rt::CycleAction::kStop : rt::CycleAction::kContinue;
  }
};

TEST(PeriodicLoop, RunStopsWhenTheCallbackAsksAndPublishesAFinalSummary) {
  rt::SimulatedClock clock;
  rt::PeriodicLoop loop(clock, config());
  Recorder rec;
  rec.clock = &clock;
  rec.stop_after = 7;
  rec.seen.reserve(16);
  std::atomic<bool> stop{false};
  rt::LatestValue<rt::LoopSummary> summaries;
  EXPECT_EQ(loop.run(rt::CycleCallback::bind(rec), stop, &summaries), 7u);
  ASSERT_EQ(rec.seen.size(), 7u);
  EXPECT_EQ(rec.seen[3].dt_ns, kPeriod);
  rt::LoopSummary s;
  ASSERT_GT(summaries.read(s), 0u);
  EXPECT_TRUE(s.finished);
  EXPECT_EQ(s.cycles, 7u);
  EXPECT_EQ(s.compute.max_ns, 2'000'000);
}

TEST(PeriodicLoop, RunHonoursTheStopFlagAndCycleLimit) {
  rt::SimulatedClock clock;
  rt::PeriodicLoop loop(clock, config());
  Recorder rec;
  rec.clock = &clock;
  rec.stop_after = 1000;
  rec.seen.reserve(16);
  std::atomic<bool> stop{false};
  EXPECT_EQ(loop.run(rt::CycleCallback::bind(rec), stop, nullptr, 5), 5u);
  stop = true;
  EXPECT_EQ(loop.run(rt::CycleCallback::bind(rec), stop), 0u);
  EXPECT_EQ(rec.seen.size(), 5u);
}

TEST(PeriodicLoop, SummaryPrintsAsOneStatusLine) {
  rt::SimulatedClock clock;
  rt::PeriodicLoop loop(clock, config(/*max_late=*/0));
  loop.start_at(kPeriod);
  clock.inject_wake_latency(76'000);
  cycle(loop, clock, 45'000'000);
  cycle(loop, clock, 13'000);
  const std::string text = rt::describe(rt::summarize(loop.stats()));
  EXPECT_EQ(
      text,
      "cycles 2, wake p50/p99/max 76/76/76 us, compute 13/45000/45000 us, overruns 1, missed periods 1, "
      "late 1 (longest run 1), overrun fault: yes")
      << text;
}

TEST(PeriodicLoop, APhaseSetsTheGridTheReleasesFallOn) {
  // Started 3.7 periods in, phase 10 ms: the first grid instant at least a period later is 5.5.
  rt::SimulatedClock clock(3 * kPeriod + 14'000'000);
  rt::LoopConfig c = config();
  c.phase_ns = kPeriod / 2;
  rt::PeriodicLoop loop(clock, c);
  loop.start();
  for (int k = 0; k < 3; ++k) {
    clock.inject_wake_latency(50'000);
    EXPECT_EQ(cycle(loop, clock, 1'000'000).release_ns, (5 + k) * kPeriod + kPeriod / 2);
  }
}

TEST(PeriodicLoop, AStartOnTheGridItselfReleasesOnePeriodLater) {
  rt::SimulatedClock clock(7 * kPeriod + 250);
  rt::LoopConfig c = config();
  c.phase_ns = 250;
  rt::PeriodicLoop loop(clock, c);
  loop.start();
  EXPECT_EQ(cycle(loop, clock, 0).release_ns, 8 * kPeriod + 250);
}

TEST(PeriodicLoop, RejectsAPhaseOutsideThePeriod) {
  rt::SimulatedClock clock;
  for (const std::int64_t phase : {std::int64_t{-2}, kPeriod, kPeriod + 1}) {
    rt::LoopConfig c = config();
    c.phase_ns = phase;
    EXPECT_THROW((void)rt::PeriodicLoop<rt::SimulatedClock>(clock, c), std::invalid_argument) << phase;
  }
}

TEST(PeriodicLoop, RejectsANonPositivePeriod) {
  rt::SimulatedClock clock;
  rt::LoopConfig c;
  c.period_ns = 0;
  EXPECT_THROW((void)rt::PeriodicLoop<rt::SimulatedClock>(clock, c), std::invalid_argument);
}

}  // namespace
