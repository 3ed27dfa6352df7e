// The control core's tick alone, replayed on the calling thread (no rt thread, no cyclictest, no
// load), for a repeatable profile: the lock-step trial bench_rt_latency replays (from 1 s before
// the first Arm Search), ticked through a fresh core. Two uses:
//   - instructions per tick, which repeat exactly on a loaded machine (bench/rt/core-tick-instructions):
//       bench_core_ticks --save=/tmp/trial.bin        (record natively once; rendering is slow
//       valgrind --tool=callgrind --instr-atstart=no    under valgrind)
//         --toggle-collect='fsm::ControlCore::tick*' bench_core_ticks --load=/tmp/trial.bin
//     and the distinct code lines, data lines and code pages a tick touches after --cold's
//     eviction, the same way (bench/rt/core-tick-footprint);
//   - the tick's own time: --repeat=N replays N times and keeps each tick's fastest pass, so the
//     p50/p99 printed by state are the core's cost rather than the machine's noise; --cold
//     evicts the caches before each tick, as 20 ms of other work does on the rt thread; --paced
//     sleeps a period before each tick, as the rt thread does (the CPU idles and goes cold).
// --seconds=N (default 30) sets the phase; --config=FILE another valved.yaml. Exits 1 when a
// replayed command differs from the recorded one (the core is not deterministic).
#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <valgrind/callgrind.h>

#include "daemon/config/config.hpp"
#include "daemon/config/core_params.hpp"
#include "daemon/config/robot_loader.hpp"
#include "rt/clock.hpp"
#include "rt/cycle_info.hpp"
#include "trial_recording.hpp"

namespace {

double percentile_us(std::vector<std::int64_t> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return static_cast<double>(v[std::min(v.size() - 1, rank > 0 ? rank - 1 : 0)]) / 1e3;
}

}  // namespace

int main(int argc, char** argv) {
  int seconds = 30;
  int repeat = 1;
  bool cold = false;
  bool paced = false;
  std::string config_path = std::string(VALVED_SOURCE_DIR) + "/etc/valved.yaml";
  const char* save_path = nullptr;
  const char* load_path = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--seconds=", 10) == 0) seconds = std::max(1, std::atoi(argv[i] + 10));
    if (std::strncmp(argv[i], "--repeat=", 9) == 0) repeat = std::max(1, std::atoi(argv[i] + 9));
    if (std::strcmp(argv[i], "--cold") == 0) cold = true;
    if (std::strcmp(argv[i], "--paced") == 0) paced = true;
    if (std::strncmp(argv[i], "--config=", 9) == 0) config_path = argv[i] + 9;
    if (std::strncmp(argv[i], "--save=", 7) == 0) save_path = argv[i] + 7;
    if (std::strncmp(argv[i], "--load=", 7) == 0) load_path = argv[i] + 7;
  }
  const valved::Config config = valved::load_config(config_path);
  const kinematics::RobotDescription robot = valved::load_robot(config);
  const fsm::CoreParams params = valved::to_core_params(config);
  const double dt = config.control.period_s;
  // The start rule of bench_rt_latency: 1 s before the first Arm Search.
  const auto lead_ticks = static_cast<std::int64_t>(std::lround(1.0 / dt));
  const auto phase_ticks = static_cast<std::int64_t>(std::lround(seconds / dt));
  bench_rt::TrialRecording trial;
  if (load_path != nullptr) {
    if (!bench_rt::load_recording(load_path, trial)) {
      std::fprintf(stderr, "bench_core_ticks: cannot read %s (written by another build?)\n", load_path);
      return 1;
    }
  } else {
    trial = bench_rt::record_trial(config, robot, 600.0 + seconds, [&](const bench_rt::TrialRecording& r) {
      const std::int64_t search = r.first_tick_in(fsm::State::kArmSearch);
      return search >= 0 && static_cast<std::int64_t>(r.ticks.size()) >=
                                std::max<std::int64_t>(0, search - lead_ticks) + phase_ticks;
    });
    if (save_path != nullptr && !bench_rt::save_recording(trial, save_path)) {
      std::fprintf(stderr, "bench_core_ticks: cannot write %s\n", save_path);
      return 1;
    }
  }
  const std::int64_t search = trial.first_tick_in(fsm::State::kArmSearch);
  if (search < 0) {
    std::fprintf(stderr, "bench_core_ticks: the recorded trial never reached Arm Search\n");
    return 1;
  }
  const std::int64_t start = std::max<std::int64_t>(0, search - lead_ticks);
  const std::int64_t ticks =
      std::min<std::int64_t>(phase_ticks, static_cast<std::int64_t>(trial.ticks.size()) - start);

  // Each pass a fresh core over the same ticks; a tick's cost is its fastest pass (the others
  // add the machine's noise), so the distribution below is the core's own.
  std::vector<std::int64_t> best(static_cast<std::size_t>(ticks), INT64_MAX);
  std::vector<fsm::State> state(static_cast<std::size_t>(ticks), fsm::State::kIdle);
  std::uint64_t mismatched = 0;
  int transitions = 0;
  rt::MonotonicClock clock;
  std::vector<std::uint64_t> evict(cold ? 2u * 1024 * 1024 : 0, 1);  // 16 MiB, past the caches
  std::uint64_t sink = 0;
  for (int pass = 0; pass < repeat; ++pass) {
    auto replay = std::make_unique<bench_rt::CoreReplay>(trial, robot, params);
    replay->fast_forward(start);
    const rt::CycleInfo info{};
    CALLGRIND_START_INSTRUMENTATION;
    for (std::int64_t k = 0; k < ticks; ++k) {
      state[static_cast<std::size_t>(k)] = replay->core().machine().state();
      for (std::size_t i = 0; i < evict.size(); i += 8) sink += ++evict[i];
      if (paced) clock.sleep_until_ns(clock.now_ns() + std::lround(dt * 1e9));
      const std::int64_t t0 = clock.now_ns();
      (void)replay->on_cycle(info);
      auto& b = best[static_cast<std::size_t>(k)];
      b = std::min(b, clock.now_ns() - t0);
    }
    CALLGRIND_STOP_INSTRUMENTATION;
    mismatched += replay->mismatched_ticks();
    transitions = replay->transitions();
  }
  if (sink == 1) std::printf(" ");  // keeps the eviction loop
  std::printf("ticks %lld (from t = %.2f s), %d passes, %llu differ from the recording, %d transitions\n",
              static_cast<long long>(ticks), trial.ticks[static_cast<std::size_t>(start)].t, repeat,
              static_cast<unsigned long long>(mismatched), transitions);
  std::printf("fastest pass per tick [us]      p50       p99       max   ticks\n");
  std::printf("  %-26s %9.1f %9.1f %9.1f %7lld\n", "all", percentile_us(best, 0.5), percentile_us(best, 0.99),
              percentile_us(best, 1.0), static_cast<long long>(ticks));
  for (int st = 0; st < fsm::kStateCount; ++st) {
    std::vector<std::int64_t> v;
    for (std::size_t k = 0; k < best.size(); ++k)
      if (static_cast<int>(state[k]) == st) v.push_back(best[k]);
    if (v.empty()) continue;
    std::printf("  %-26s %9.1f %9.1f %9.1f %7zu\n", fsm::to_string(static_cast<fsm::State>(st)),
                percentile_us(v, 0.5), percentile_us(v, 0.99), percentile_us(v, 1.0), v.size());
  }
  return mismatched == 0 ? 0 : 1;
}
