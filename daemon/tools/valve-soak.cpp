// valve-soak: the lock-step soak. A scene's operator schedule repeated to N valves and played in
// one LockstepRunner run (the daemon's control core in simulated time); the process's heap
// (mallinfo2) and open descriptors are sampled after every judged valve. Prints a table and
// writes DIR/soak-lockstep.json; exit 0 only if every valve was turned without contact, the heap
// grew by no more than --heap-bound-kib after the warm-up valve and no descriptor was added.
//
//   valve-soak --valves 1000 [--scene etc/scenes/paper.yaml] [--config etc/valved.yaml]
//              [--seed 1] [--warmup 5] [--heap-bound-kib 256] [--out DIR]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "daemon/config/config.hpp"
#include "daemon/config/config_error.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "daemon/drivers/lockstep/lockstep_soak.hpp"

namespace {

constexpr int kExitUsage = 2;

struct Args {
  std::string scene = "etc/scenes/paper.yaml";
  std::string config = "etc/valved.yaml";
  std::string out;
  long valves = 1000;
  long warmup = 5;
  long seed = 1;
  long heap_bound_kib = 256;
};

[[noreturn]] void usage_error(const std::string& what) {
  std::fprintf(stderr,
               "valve-soak: %s\n"
               "usage: valve-soak --valves N [--scene FILE] [--config FILE] [--seed S] [--warmup K]\n"
               "                  [--heap-bound-kib B] [--out DIR]\n",
               what.c_str());
  std::exit(kExitUsage);
}

long parse_long(const char* s, long lo, const char* flag) {
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  if (end == s || *end != '\0' || v < lo) usage_error(std::string("bad value for ") + flag + ": " + s);
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string f = argv[i];
    if (i + 1 >= argc) usage_error("missing value for " + f);
    const char* v = argv[++i];
    if (f == "--valves") {
      a.valves = parse_long(v, 2, "--valves");
    } else if (f == "--warmup") {
      a.warmup = parse_long(v, 1, "--warmup");
    } else if (f == "--seed") {
      a.seed = parse_long(v, 0, "--seed");
    } else if (f == "--heap-bound-kib") {
      a.heap_bound_kib = parse_long(v, 0, "--heap-bound-kib");
    } else if (f == "--scene") {
      a.scene = v;
    } else if (f == "--config") {
      a.config = v;
    } else if (f == "--out") {
      a.out = v;
    } else {
      usage_error("unknown argument " + f);
    }
  }
  if (a.valves <= a.warmup) usage_error("--valves must exceed --warmup");
  try {
    const valved::Config config = valved::load_config(a.config);
    const kinematics::RobotDescription robot = valved::load_robot(config);
    const sim::Scene base = valved::load_scene(a.scene, robot);
    valved::SoakOptions options;
    options.valves = static_cast<int>(a.valves);
    options.warmup_valve = static_cast<int>(a.warmup);
    options.seed = static_cast<std::uint64_t>(a.seed);
    options.heap_growth_bound = static_cast<std::size_t>(a.heap_bound_kib) * 1024;
    // A progress line every tenth of the run: the soak takes most of an hour at 1,000 valves.
    const int every = std::max(1, options.valves / 10);
    options.on_sample = [&](const valved::SoakSample& s) {
      if (s.valve % every != 0 && s.valve != options.warmup_valve) return;
      std::printf("soak-lockstep: valve %5d at %9.1f s simulated: %s, heap %zu B, fds %d\n", s.valve,
                  s.sim_time_s, s.success ? "turned" : "FAILED", s.footprint.heap_bytes,
                  s.footprint.open_fds);
      std::fflush(stdout);
    };
    const valved::SoakReport r = valved::run_lockstep_soak(config, robot, base, options);

    std::printf("\nsoak-lockstep: %ld valves, %.0f s simulated in %.0f s wall (%.1fx real time)\n", a.valves,
                r.sim_time_s, r.wall_time_s, r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0.0);
    const std::string warm = "after valve " + std::to_string(a.warmup);
    std::printf("  %-26s %14s %14s %12s\n", "", warm.c_str(), "last", "growth");
    std::printf("  %-26s %14zu %14zu %12lld  (bound %ld KiB)\n", "heap in use [B]", r.baseline.heap_bytes,
                r.last.heap_bytes, r.heap_growth_bytes, a.heap_bound_kib);
    std::printf("  %-26s %14zu %14zu\n", "mmapped chunks", r.baseline.mmapped_chunks, r.last.mmapped_chunks);
    std::printf("  %-26s %14d %14d %12d  (peak %d, bound 0)\n", "open descriptors", r.baseline.open_fds,
                r.last.open_fds, r.fd_growth, r.fd_peak_growth);
    std::printf("  valves turned %d, failed %d, collisions %d; heap peak growth %lld B\n", r.succeeded,
                r.failed, r.collisions, r.heap_peak_growth_bytes);
    std::printf("soak-lockstep: %s\n", r.passed ? "PASS" : "FAIL");

    if (!a.out.empty()) {
      std::filesystem::create_directories(a.out);
      const std::string path = a.out + "/soak-lockstep.json";
      std::FILE* f = std::fopen(path.c_str(), "w");
      if (f == nullptr) throw std::runtime_error("cannot write " + path);
      std::fprintf(
          f,
          "{\n  \"valves\": %ld,\n  \"warmup_valve\": %ld,\n  \"seed\": %ld,\n"
          "  \"sim_time_s\": %.1f,\n  \"wall_time_s\": %.1f,\n  \"succeeded\": %d,\n  \"failed\": %d,\n"
          "  \"collisions\": %d,\n  \"heap_bytes_warmup\": %zu,\n  \"heap_bytes_last\": %zu,\n"
          "  \"heap_growth_bytes\": %lld,\n  \"heap_peak_growth_bytes\": %lld,\n"
          "  \"heap_growth_bound_bytes\": %ld,\n  \"fds_warmup\": %d,\n  \"fds_last\": %d,\n"
          "  \"fd_peak_growth\": %d,\n  \"samples\": [",
          a.valves, a.warmup, a.seed, r.sim_time_s, r.wall_time_s, r.succeeded, r.failed, r.collisions,
          r.baseline.heap_bytes, r.last.heap_bytes, r.heap_growth_bytes, r.heap_peak_growth_bytes,
          a.heap_bound_kib * 1024, r.baseline.open_fds, r.last.open_fds, r.fd_peak_growth);
      for (std::size_t k = 0; k < r.samples.size(); ++k) {
        const valved::SoakSample& s = r.samples[k];
        std::fprintf(f,
                     "%s\n    {\"valve\": %d, \"sim_time_s\": %.2f, \"success\": %s, \"heap_bytes\": %zu, "
                     "\"fds\": %d}",
                     k ? "," : "", s.valve, s.sim_time_s, s.success ? "true" : "false",
                     s.footprint.heap_bytes, s.footprint.open_fds);
      }
      std::fprintf(f, "\n  ],\n  \"passed\": %s\n}\n", r.passed ? "true" : "false");
      std::fclose(f);
      std::printf("soak-lockstep: wrote %s\n", path.c_str());
    }
    return r.passed ? 0 : 1;
  } catch (const valved::ConfigError& e) {
    std::fprintf(stderr, "valve-soak: %s\n", e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "valve-soak: %s\n", e.what());
    return 1;
  }
}
