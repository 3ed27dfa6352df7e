#include "rt/loop_stats.hpp"

#include <cstdio>

namespace rt {

std::string describe(const LoopSummary& s) {
  char line[320];
  auto us = [](std::int64_t ns) { return static_cast<double>(ns) / 1000.0; };
  std::snprintf(line, sizeof line,
                "cycles %llu, wake p50/p99/max %.0f/%.0f/%.0f us, compute %.0f/%.0f/%.0f us, overruns %llu, "
                "missed periods %llu, late %llu (longest run %u), overrun fault: %s%s",
                static_cast<unsigned long long>(s.cycles), us(s.wake_latency.p50_ns),
                us(s.wake_latency.p99_ns), us(s.wake_latency.max_ns), us(s.compute.p50_ns),
                us(s.compute.p99_ns), us(s.compute.max_ns), static_cast<unsigned long long>(s.overruns),
                static_cast<unsigned long long>(s.missed_periods),
                static_cast<unsigned long long>(s.late_cycles), s.longest_late_run,
                s.overrun_fault ? "yes" : "no", s.finished ? ", finished" : "");
  return line;
}

}  // namespace rt
