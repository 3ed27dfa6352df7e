#pragma once
/// valved::run_lockstep_soak: a long operator schedule (a scene's schedule repeated to N valves)
/// played in one LockstepRunner run, with the process's heap and open descriptors sampled after
/// every judged valve, to show that the control core, vision and simulator hold no resource per
/// job. The verdict compares the last sample with the one after a warm-up valve.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "daemon/config/config.hpp"
#include "kinematics/robot_description.hpp"
#include "sim/scene.hpp"

namespace valved {

/// What the process holds at one moment. Reads /proc/self/fd (not RT-safe).
struct Footprint {
  std::size_t heap_bytes = 0;      ///< malloc'd bytes in use, every arena and mmapped chunk (mallinfo2)
  std::size_t mmapped_chunks = 0;  ///< malloc chunks of their own mapping (mallinfo2 hblks: frames)
  int open_fds = 0;                ///< entries of /proc/self/fd (the directory's own descriptor excluded)
};

/// The calling process's footprint now.
Footprint sample_footprint();

/// `base`'s schedule repeated in order to `valves` commands, each due at t = 0 and run one after
/// the other (priority = position), with `base`'s valves, turns and timeouts.
sim::Scene soak_scene(const sim::Scene& base, int valves);

struct SoakSample {
  int valve = 0;  ///< judged valves so far (1-based)
  double sim_time_s = 0.0;
  bool success = false;
  Footprint footprint;
};

struct SoakOptions {
  int valves = 1000;
  int warmup_valve = 5;                       ///< the footprint after this valve is the baseline
  std::size_t heap_growth_bound = 256 << 10;  ///< [bytes] allowed last - baseline
  std::uint64_t seed = 1;
  std::function<void(const SoakSample&)> on_sample;  ///< after every judged valve (progress)
};

struct SoakReport {
  std::vector<SoakSample> samples;  ///< one per judged valve (reserved before the run)
  int succeeded = 0;
  int failed = 0;
  int collisions = 0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  Footprint baseline;                    ///< after warmup_valve
  Footprint last;                        ///< after the last valve
  long long heap_growth_bytes = 0;       ///< last - baseline (may be negative)
  long long heap_peak_growth_bytes = 0;  ///< the largest sample after the baseline, - baseline
  int fd_growth = 0;                     ///< last - baseline
  int fd_peak_growth = 0;
  bool heap_flat = false;  ///< heap_growth_bytes <= heap_growth_bound
  bool fds_flat = false;   ///< no sample after the baseline holds more descriptors
  bool passed = false;     ///< every valve turned, no collision, heap and descriptors flat
};

/// Runs the soak in this thread. Throws what LockstepRunner throws on a bad set-up, and
/// std::invalid_argument when valves <= warmup_valve or the base schedule is empty.
SoakReport run_lockstep_soak(const Config& config, const kinematics::RobotDescription& nominal,
                             const sim::Scene& base, const SoakOptions& options);

}  // namespace valved
