// The control thread's wake-up latency and compute time at the paper's 20 ms period, idle and with
// both cores loaded, side by side with cyclictest (rt-tests) at the same period and priority,
// running at the same time in the same run. The periodic thread runs the real fsm::ControlCore,
// fed each tick with the simulator's joint reading, the cameras' vision results and the operator's
// commands of a closed-loop trial of etc/valved.yaml's scene recorded beforehand in lock-step
// (trial_recording.hpp): rendering and vision never run on the rt thread, as in the daemon.
// Each phase starts a fresh core 1 s before the trial's first Arm Search (the earlier ticks are
// replayed off the rt thread), so even a quick run measures the arm's steps, not the head's sweep.
// Both threads run on the same CPU at the same priority: cyclictest pins its thread (to CPU 0
// when not told otherwise), so the control thread is pinned with it, or the two would be measured
// on different CPUs with different interrupts. The CPU is etc/valved.yaml's rt.cpu, or the last
// online CPU when that is -1 (--cpu=N overrides). Both quantiles are upper bounds of the bucket the
// order statistic falls in: cyclictest's 1 us buckets hold [b, b + 1) us.
// Figures (all us unless named otherwise):
//   rt.{idle,loaded}.{wake,compute,cyclictest}_{p50,p99,max}_us,
//   rt.{idle,loaded}.wake_p99_ratio_vs_cyclictest, and the headline rt.wake_p99_us, rt.wake_max_us,
//   rt.cyclictest_p99_us, rt.cyclictest_max_us, rt.wake_p99_ratio_vs_cyclictest, rt.compute_p99_us and
//   rt.compute_max_us (worst of the two phases), rt.missed_periods (sum); what the core did:
//   rt.{idle,loaded}.core_transitions, core_states_visited, replay_mismatched_ticks (commands that differ
//   from the recorded trial's, 0 unless a missed period made the core hold), core_tick_p99_us.STATE
//   (core.tick() alone, by the state it started in), and rt.trial_record_s (wall time of the recording).
// The two grids are half a period apart (--offset-us): on a VM whose idle vCPU halts, the second of
// two wake-ups less than a few ms apart finds the CPU awake and is 2-4x faster than the first, so a
// chance offset between them (they start a few ms apart) decided which of the two looked better.
// cyclictest's --secaligned puts its releases on whole seconds + the offset, ours on whole seconds.
// rt.idle_poll (etc/valved.yaml; --idle-poll=on|off overrides) keeps the shared CPU from halting
// between cycles, for both threads alike; rt.idle_poll in the figures says which was measured.
// Usage: see kUsage below. Exits 1 when a phase's core made no transition (it did not run the
// procedure) or cyclictest gave no result, 2 on a bad option.
#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <pthread.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bench_report.hpp"
#include "daemon/config/config.hpp"
#include "daemon/config/core_params.hpp"
#include "daemon/config/robot_loader.hpp"
#include "rt/latency_histogram.hpp"
#include "rt/periodic_thread.hpp"
#include "trial_recording.hpp"

namespace {

constexpr const char* kUsage =
    "usage: bench_rt_latency [--mode=full|quick] [--json=FILE] [--seconds=N] [--config=FILE] [--cpu=N]\n"
    "                        [--offset-us=N] [--phase=idle|loaded] [--idle-poll=on|off]\n"
    "  --mode=full      150 s per phase (idle, then both cores loaded): 5 minutes; quick: 15 s\n"
    "  --seconds=N      N s per phase instead\n"
    "  --config=FILE    the valved.yaml whose scene, core parameters and rt section are used\n"
    "                   (default: the source tree's etc/valved.yaml)\n"
    "  --cpu=N          the CPU both threads are pinned to (default: rt.cpu, or the last CPU)\n"
    "  --offset-us=N    cyclictest's releases N us after ours, 0 <= N < period (default: half a period)\n"
    "  --phase=P        only the idle or only the loaded phase (headline figures then from that one)\n"
    "  --idle-poll=X    keep the CPU from halting between cycles, or not (default: rt.idle_poll)\n";

constexpr int kHistogramUs = 20'000;  // cyclictest -h: one bucket per us up to a period

struct Figures {
  rt::LatencySummary wake;
  rt::LatencySummary compute;
  rt::LatencySummary cyclictest;  // from its histogram, in ns for symmetry
  std::uint64_t missed = 0;
  std::uint64_t overruns = 0;
  bool cyclictest_ok = false;
  std::string rt_outcome;
};

// Busy loops at normal priority, touching a few MiB so caches and memory bandwidth are loaded too.
class CpuLoad {
 public:
  void start(unsigned threads) {
    stop_ = false;
    for (unsigned i = 0; i < threads; ++i) {
      workers_.emplace_back([this] {
        std::vector<std::uint64_t> buffer(512 * 1024, 1);  // 4 MiB
        std::uint64_t x = 1;
        while (!stop_.load(std::memory_order_relaxed)) {
          for (std::size_t k = 0; k < buffer.size(); k += 8) {
            x = x * 6364136223846793005ull + buffer[k];
            buffer[k] = x;
          }
        }
        sink_.fetch_add(x, std::memory_order_relaxed);
      });
    }
  }
  void stop() {
    stop_ = true;
    for (auto& t : workers_) t.join();
    workers_.clear();
  }

 private:
  std::vector<std::thread> workers_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> sink_{0};
};

// cyclictest's histogram output (-q -h N): "BUCKET_US COUNT" lines, then "# ..." summary lines.
bool parse_cyclictest(const std::string& out, rt::LatencySummary& s) {
  std::vector<std::uint64_t> counts;
  long long max_us = -1, min_us = -1;
  std::uint64_t overflows = 0;
  std::size_t pos = 0;
  while (pos < out.size()) {
    const std::size_t end = std::min(out.find('\n', pos), out.size());
    const std::string line = out.substr(pos, end - pos);
    pos = end + 1;
    long long a = 0;
    unsigned long long b = 0;
    if (line.rfind("# Max Latencies:", 0) == 0) {
      max_us = std::atoll(line.c_str() + 16);
    } else if (line.rfind("# Min Latencies:", 0) == 0) {
      min_us = std::atoll(line.c_str() + 16);
    } else if (line.rfind("# Histogram Overflows:", 0) == 0) {
      overflows = std::strtoull(line.c_str() + 22, nullptr, 10);
    } else if (!line.empty() && line[0] != '#' && std::sscanf(line.c_str(), "%lld %llu", &a, &b) == 2) {
      if (a >= 0 && a < kHistogramUs) {
        if (counts.size() <= static_cast<std::size_t>(a)) counts.resize(static_cast<std::size_t>(a) + 1, 0);
        counts[static_cast<std::size_t>(a)] += b;
      }
    }
  }
  std::uint64_t total = overflows;
  for (auto c : counts) total += c;
  if (total == 0 || max_us < 0) return false;
  auto quantile_us = [&](double q) -> long long {
    const auto rank =
        std::max<std::uint64_t>(1, static_cast<std::uint64_t>(q * static_cast<double>(total) + 0.999999));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < counts.size(); ++i) {
      seen += counts[i];
      if (seen >= rank) return static_cast<long long>(i);
    }
    return max_us;  // in the overflow: at most the max
  };
  // Upper bound of the bucket, as rt::LatencyHistogram reports, never above the max.
  auto upper_ns = [&](double q) { return std::min(max_us * 1000, quantile_us(q) * 1000 + 999); };
  s.count = total;
  s.min_ns = min_us * 1000;
  s.max_ns = max_us * 1000;
  s.p50_ns = upper_ns(0.50);
  s.p99_ns = upper_ns(0.99);
  return true;
}

std::string run_capture(const std::string& command) {
  std::string out;
  std::FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[65536];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  pclose(pipe);
  return out;
}

// One phase: cyclictest and the control thread run together for `seconds`.
Figures run_phase(int seconds, std::int64_t period_ns, std::int64_t offset_ns, int priority, int cpu,
                  bool idle_poll, bool loaded, rt::CycleCallback callback) {
  Figures f;
  CpuLoad load;
  if (loaded) load.start(std::max(2u, std::thread::hardware_concurrency()));

  std::string cyclictest_out;
  std::thread cyclictest([&] {
    const std::string cmd = "cyclictest -q -m -t1 -a" + std::to_string(cpu) + " -p" +
                            std::to_string(priority) + " -i" + std::to_string(period_ns / 1000) + " -h" +
                            std::to_string(kHistogramUs) + " -D" + std::to_string(seconds) +
                            " --secaligned=" + std::to_string(offset_ns / 1000) + " 2>&1";
    cyclictest_out = run_capture(cmd);
  });

  rt::ThreadConfig config;
  config.name = "valved-control";
  config.loop.period_ns = period_ns;
  config.loop.phase_ns = 0;  // whole seconds, as cyclictest's --secaligned (1 s is a whole number of periods)
  config.rt.mode = rt::RtMode::kTry;
  config.rt.priority = priority;
  config.rt.cpu = cpu;
  config.rt.idle_poll = idle_poll;
  config.rt.lock_memory = true;
  rt::PeriodicThread thread;
  f.rt_outcome = thread.start(config, callback).describe();
  std::this_thread::sleep_for(std::chrono::seconds(seconds));
  thread.stop();
  cyclictest.join();
  if (loaded) load.stop();

  const rt::LoopStats& s = thread.stats();
  f.wake = s.wake_latency.summary();
  f.compute = s.compute.summary();
  f.missed = s.missed_periods;
  f.overruns = s.overruns;
  f.cyclictest_ok = parse_cyclictest(cyclictest_out, f.cyclictest);
  if (!f.cyclictest_ok)
    std::fprintf(stderr, "bench_rt_latency: no cyclictest result:\n%.2000s\n", cyclictest_out.c_str());
  return f;
}

double us(std::int64_t ns) {
  return static_cast<double>(ns) / 1000.0;
}

void print_row(const char* what, const rt::LatencySummary& s) {
  std::printf("  %-22s %9.1f %9.1f %9.1f  (n=%llu)\n", what, us(s.p50_ns), us(s.p99_ns), us(s.max_ns),
              static_cast<unsigned long long>(s.count));
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Options options = bench::parse_options(argc, argv);
  int seconds = options.quick ? 15 : 150;
  std::string config_path = std::string(VALVED_SOURCE_DIR) + "/etc/valved.yaml";
  int cpu = -1;
  long long offset_us = -1;
  std::string only_phase;  // empty: both
  int idle_poll = -1;      // -1: the config's
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name, long long& out) {
      const std::size_t n = std::strlen(name);
      if (a.compare(0, n, name) != 0) return false;
      char* end = nullptr;
      out = std::strtoll(a.c_str() + n, &end, 10);
      if (end == a.c_str() + n || *end != '\0' || out < 0) {
        std::fprintf(stderr, "bench_rt_latency: %s needs a whole number >= 0\n%s", a.c_str(), kUsage);
        std::exit(2);
      }
      return true;
    };
    long long n = 0;
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (value("--seconds=", n)) {
      seconds = static_cast<int>(std::clamp(n, 1LL, 86'400LL));
    } else if (value("--cpu=", n)) {
      cpu = static_cast<int>(std::min(n, 1023LL));
    } else if (value("--offset-us=", n)) {
      offset_us = n;
    } else if (a == "--idle-poll=on" || a == "--idle-poll=off") {
      idle_poll = a == "--idle-poll=on" ? 1 : 0;
    } else if (a == "--phase=idle" || a == "--phase=loaded") {
      only_phase = a.substr(8);
    } else if (a.rfind("--config=", 0) == 0) {
      config_path = a.substr(9);
    } else {
      std::fprintf(stderr, "bench_rt_latency: unknown option %s\n%s", a.c_str(), kUsage);
      return 2;
    }
  }
  if (std::system("command -v cyclictest >/dev/null 2>&1") != 0) {
    std::fprintf(stderr, "bench_rt_latency: cyclictest not found (Debian package rt-tests)\n");
    return 1;
  }

  // The trial the core replays: from 1 s before the first Arm Search, a phase's worth of ticks
  // and 5 s more (missed periods skip ticks; stopping the thread takes up to a period).
  const valved::Config config = valved::load_config(config_path);
  const kinematics::RobotDescription robot = valved::load_robot(config);
  const fsm::CoreParams params = valved::to_core_params(config);
  const double dt = config.control.period_s;
  const int priority = config.rt.priority;
  const bool poll = idle_poll < 0 ? config.rt.idle_poll : idle_poll == 1;
  if (cpu < 0)
    cpu = config.rt.cpu >= 0 ? config.rt.cpu
                             : static_cast<int>(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN))) - 1;
  const auto period_ns = static_cast<std::int64_t>(std::lround(dt * 1e9));
  if (1'000'000'000 % period_ns != 0) {
    std::fprintf(stderr,
                 "bench_rt_latency: the period (%lld ns) must divide a second to share cyclictest's grid\n",
                 static_cast<long long>(period_ns));
    return 1;
  }
  const std::int64_t offset_ns = offset_us < 0 ? period_ns / 2 : offset_us * 1000;
  if (offset_ns >= period_ns) {
    std::fprintf(stderr, "bench_rt_latency: --offset-us=%lld is not below the period\n%s", offset_us, kUsage);
    return 2;
  }
  const auto lead_ticks = static_cast<std::int64_t>(std::lround(1.0 / dt));
  const auto phase_ticks = static_cast<std::int64_t>(std::lround((seconds + 5.0) / dt));
  std::printf("recording a lock-step trial of %s for the core to replay...\n", config.backend.scene.c_str());
  std::fflush(stdout);
  std::int64_t start = -1;
  const bench_rt::TrialRecording trial =
      bench_rt::record_trial(config, robot, 600.0 + seconds, [&](const bench_rt::TrialRecording& r) {
        if (start < 0 && r.ticks.back().state == fsm::State::kArmSearch)
          start = std::max<std::int64_t>(0, static_cast<std::int64_t>(r.ticks.size()) - 1 - lead_ticks);
        return start >= 0 && static_cast<std::int64_t>(r.ticks.size()) >= start + phase_ticks;
      });
  if (start < 0) {
    std::fprintf(stderr, "bench_rt_latency: the recorded trial never reached Arm Search\n");
    return 1;
  }
  std::printf("  %zu ticks, %llu frames rendered and processed in %.1f s; phases start at t = %.2f s\n",
              trial.ticks.size(), static_cast<unsigned long long>(trial.frames), trial.wall_s,
              trial.ticks[static_cast<std::size_t>(start)].t);

  bench::Report report;
  report.set("rt.trial_record_s", trial.wall_s);
  double worst_ratio = 0.0, worst_wake_p99 = 0.0, worst_wake_max = 0.0, worst_ct_p99 = 0.0,
         worst_ct_max = 0.0, worst_compute_p99 = 0.0, worst_compute_max = 0.0;
  std::uint64_t missed = 0;
  bool ok = true;
  for (const bool loaded : {false, true}) {
    const char* phase = loaded ? "loaded" : "idle";
    if (!only_phase.empty() && only_phase != phase) continue;
    // A fresh core per phase, brought to the phase's start off the rt thread; it plans on a
    // planner thread off the rt CPU, as the daemon's does.
    auto replay = std::make_unique<bench_rt::CoreReplay>(trial, robot, params, true);
    replay->start_planner(cpu);
    replay->fast_forward(start);
    std::printf(
        "rt latency, %s, %d s at %.0f ms, SCHED_FIFO %d on CPU %d, cyclictest alongside %.3f ms later, "
        "control core from %s...\n",
        phase, seconds, dt * 1e3, priority, cpu, static_cast<double>(offset_ns) / 1e6,
        fsm::to_string(replay->core().machine().state()));
    std::fflush(stdout);
    const Figures f = run_phase(seconds, period_ns, offset_ns, priority, cpu, poll, loaded,
                                rt::CycleCallback::bind(*replay));
    std::printf("  %s\n  %-22s %9s %9s %9s\n", f.rt_outcome.c_str(), "us", "p50", "p99", "max");
    print_row("valved wake-up", f.wake);
    print_row("cyclictest", f.cyclictest);
    print_row("control core compute", f.compute);
    std::printf("  core: %d transitions, %llu of %llu ticks differ from the recorded trial's commands%s\n",
                replay->transitions(), static_cast<unsigned long long>(replay->mismatched_ticks()),
                static_cast<unsigned long long>(f.compute.count),
                replay->ticks_past_end() > 0 ? " (the recording ran out)" : "");
    for (int i = 0; i < replay->stored_transitions(); ++i) {
      const auto& tr = replay->transition(i);
      std::printf("    [%7.2f s] %s -> %s (%s)\n", tr.t, fsm::to_string(tr.from), fsm::to_string(tr.to),
                  fsm::to_string(tr.reason));
    }
    const std::string p = std::string("rt.") + phase + ".";
    std::printf("  core.tick() alone, by state   p50       p99       max\n");
    for (int st = 0; st < fsm::kStateCount; ++st) {
      const auto state = static_cast<fsm::State>(st);
      const rt::LatencySummary s = replay->tick_time(state).summary();
      if (s.count == 0) continue;
      print_row(fsm::to_string(state), s);
      report.set(p + "core_tick_p99_us." + fsm::to_string(state), us(s.p99_ns));
    }
    report.set(p + "wake_p50_us", us(f.wake.p50_ns));
    report.set(p + "wake_p99_us", us(f.wake.p99_ns));
    report.set(p + "wake_max_us", us(f.wake.max_ns));
    report.set(p + "compute_p50_us", us(f.compute.p50_ns));
    report.set(p + "compute_p99_us", us(f.compute.p99_ns));
    report.set(p + "compute_max_us", us(f.compute.max_ns));
    report.set(p + "missed_periods", static_cast<double>(f.missed));
    report.set(p + "overruns", static_cast<double>(f.overruns));
    report.set(p + "cycles", static_cast<double>(f.wake.count));
    report.set(p + "core_transitions", replay->transitions());
    report.set(p + "core_states_visited", std::popcount(replay->states_visited()));
    report.set(p + "replay_mismatched_ticks", static_cast<double>(replay->mismatched_ticks()));
    worst_wake_p99 = std::max(worst_wake_p99, us(f.wake.p99_ns));
    worst_wake_max = std::max(worst_wake_max, us(f.wake.max_ns));
    worst_compute_p99 = std::max(worst_compute_p99, us(f.compute.p99_ns));
    worst_compute_max = std::max(worst_compute_max, us(f.compute.max_ns));
    missed += f.missed;
    if (replay->transitions() == 0) {
      std::fprintf(stderr, "bench_rt_latency: %s: the control core made no transition\n", phase);
      ok = false;
    }
    if (f.cyclictest_ok) {
      const double ratio = static_cast<double>(f.wake.p99_ns) /
                           static_cast<double>(std::max<std::int64_t>(f.cyclictest.p99_ns, 1000));
      report.set(p + "cyclictest_p50_us", us(f.cyclictest.p50_ns));
      report.set(p + "cyclictest_p99_us", us(f.cyclictest.p99_ns));
      report.set(p + "cyclictest_max_us", us(f.cyclictest.max_ns));
      report.set(p + "wake_p99_ratio_vs_cyclictest", ratio);
      std::printf("  wake p99 / cyclictest p99 = %.2f\n", ratio);
      worst_ratio = std::max(worst_ratio, ratio);
      worst_ct_p99 = std::max(worst_ct_p99, us(f.cyclictest.p99_ns));
      worst_ct_max = std::max(worst_ct_max, us(f.cyclictest.max_ns));
    } else {
      ok = false;
    }
  }
  report.set("rt.wake_p99_us", worst_wake_p99);
  report.set("rt.wake_max_us", worst_wake_max);
  report.set("rt.compute_p99_us", worst_compute_p99);
  report.set("rt.compute_max_us", worst_compute_max);
  report.set("rt.missed_periods", static_cast<double>(missed));
  report.set("rt.phase_seconds", seconds);
  report.set("rt.cpu", cpu);
  report.set("rt.cyclictest_offset_us", static_cast<double>(offset_ns) / 1000.0);
  report.set("rt.idle_poll", poll ? 1.0 : 0.0);
  if (ok) {
    report.set("rt.cyclictest_p99_us", worst_ct_p99);
    report.set("rt.cyclictest_max_us", worst_ct_max);
    report.set("rt.wake_p99_ratio_vs_cyclictest", worst_ratio);
  }
  if (!report.finish(options)) return 1;
  return ok ? 0 : 1;
}
