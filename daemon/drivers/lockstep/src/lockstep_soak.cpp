#include "daemon/drivers/lockstep/lockstep_soak.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <stdexcept>

#include <malloc.h>

#include "daemon/drivers/lockstep/lockstep_runner.hpp"

namespace valved {

Footprint sample_footprint() {
  Footprint f;
  const struct mallinfo2 mi = mallinfo2();
  f.heap_bytes = mi.uordblks + mi.hblkhd;
  f.mmapped_chunks = mi.hblks;
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    (void)entry;
    ++n;
  }
  f.open_fds = n - 1;  // the iterator's own descriptor on /proc/self/fd
  return f;
}

sim::Scene soak_scene(const sim::Scene& base, int valves) {
  if (base.schedule.empty()) throw std::invalid_argument("soak_scene: the base scene has no schedule");
  sim::Scene s = base;
  s.schedule.clear();
  s.schedule.reserve(static_cast<std::size_t>(std::max(valves, 0)));
  for (int i = 0; i < valves; ++i) {
    sim::OperatorCommand c = base.schedule[static_cast<std::size_t>(i) % base.schedule.size()];
    // All due at once, one lit at a time in schedule order (A1): the jobs run back to back.
    c.at_s = 0.0;
    c.priority = i;
    // A queued command's timeout runs from when it is lit, so the long queue does not shorten it.
    s.schedule.push_back(c);
  }
  return s;
}

SoakReport run_lockstep_soak(const Config& config, const kinematics::RobotDescription& nominal,
                             const sim::Scene& base, const SoakOptions& options) {
  if (options.valves <= options.warmup_valve || options.warmup_valve < 1)
    throw std::invalid_argument("run_lockstep_soak: valves must exceed warmup_valve >= 1");
  const sim::Scene scene = soak_scene(base, options.valves);
  SoakReport report;
  report.samples.reserve(static_cast<std::size_t>(options.valves) + 1);
  LockstepRunner runner(config, nominal, scene, options.seed);
  RunOptions run;
  double per_valve_s = 0.0;
  for (const sim::OperatorCommand& c : base.schedule) per_valve_s = std::max(per_valve_s, c.timeout_s);
  run.max_sim_time_s = (per_valve_s + 60.0) * options.valves;
  run.record_vision_latency = false;
  run.on_outcome = [&](const CommandOutcome& o) {
    SoakSample s;
    s.valve = static_cast<int>(report.samples.size()) + 1;
    s.sim_time_s = o.finished_s;
    s.success = o.success;
    s.footprint = sample_footprint();
    report.samples.push_back(s);  // reserved: no allocation that the next sample would see
    if (options.on_sample) options.on_sample(s);
  };
  const TrialResult r = runner.run(run);
  for (const CommandOutcome& o : r.commands) (o.success ? report.succeeded : report.failed)++;
  report.collisions = r.collisions;
  report.sim_time_s = r.sim_time_s;
  report.wall_time_s = r.wall_time_s;
  if (static_cast<int>(report.samples.size()) < options.warmup_valve) return report;
  report.baseline = report.samples[static_cast<std::size_t>(options.warmup_valve) - 1].footprint;
  report.last = report.samples.back().footprint;
  const auto bytes = [](std::size_t v) { return static_cast<long long>(v); };
  report.heap_growth_bytes = bytes(report.last.heap_bytes) - bytes(report.baseline.heap_bytes);
  report.fd_growth = report.last.open_fds - report.baseline.open_fds;
  for (std::size_t k = static_cast<std::size_t>(options.warmup_valve); k < report.samples.size(); ++k) {
    const Footprint& f = report.samples[k].footprint;
    report.heap_peak_growth_bytes =
        std::max(report.heap_peak_growth_bytes, bytes(f.heap_bytes) - bytes(report.baseline.heap_bytes));
    report.fd_peak_growth = std::max(report.fd_peak_growth, f.open_fds - report.baseline.open_fds);
  }
  report.heap_flat = report.heap_growth_bytes <= static_cast<long long>(options.heap_growth_bound);
  report.fds_flat = report.fd_peak_growth <= 0;
  report.passed = report.heap_flat && report.fds_flat && report.failed == 0 && report.collisions == 0 &&
                  report.succeeded == options.valves;
  return report;
}

}  // namespace valved
