// valve-eval: runs N lock-step trials of the whole procedure on a scene with randomized valve
// poses and reports how often the valve was turned, and how accurate the estimates were.
//
//   valve-eval --scene etc/scenes/paper.yaml --trials N --seed S --out DIR
//   valve-eval --family etc/scenes/families/plant.yaml --trials N --seed S --out DIR
//              [--config etc/valved.yaml] [--targets all|schedule] [--angle-deg 90] [--jobs 1]
//              [--max-sim-s 300] [--plots DIR] [--no-latency] [--trace] [--frames DIR]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "daemon/config/config.hpp"
#include "daemon/config/config_error.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/family_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "daemon/drivers/lockstep/lockstep_runner.hpp"
#include "daemon/tools/condition_table.hpp"
#include "daemon/tools/eval_plots.hpp"
#include "fsm/state.hpp"
#include "sim/randomize_scene.hpp"
#include "sim/scene_family.hpp"

namespace {

constexpr int kExitUsage = 2;

struct Args {
  std::string scene = "etc/scenes/paper.yaml";
  std::string family;  ///< draw each trial's scene from this family instead
  std::string config = "etc/valved.yaml";
  std::string out;
  long trials = 10;
  long first_trial = 1;  ///< 1-based number of the first trial (to re-run one from a report)
  long seed = 1;
  std::string targets = "all";
  double angle_deg = 90.0;
  long jobs = 1;
  double max_sim_s = 300.0;
  bool trace = false;
  bool latency = true;  ///< camera results delayed by the scene's camera_latency
  std::string frames;   ///< save one frame a second per camera here (debugging)
  std::string plots;    ///< PNGs of the run and of some trials' traces here
  std::string fault;    ///< a named camera fault of the fault matrix (valved::camera_fault_named)
  valved::CameraFaults camera_faults;
};

[[noreturn]] void usage_error(const std::string& what) {
  std::fprintf(stderr,
               "valve-eval: %s\n"
               "usage: valve-eval --scene FILE|--family FILE --trials N --seed S --out DIR [--config FILE]\n"
               "                  [--targets all|schedule] [--angle-deg D] [--jobs J] [--max-sim-s T]\n"
               "                  [--first-trial K] [--trace] [--frames DIR] [--no-latency] [--fault NAME]\n",
               what.c_str());
  std::exit(kExitUsage);
}

long to_long(const std::string& flag, const std::string& v, long lo, long hi) {
  char* end = nullptr;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || x < lo || x > hi) {
    usage_error(flag + " expects a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                "], got '" + v + "'");
  }
  return x;
}

double to_double(const std::string& flag, const std::string& v, double lo, double hi) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(x) || x < lo || x > hi) {
    usage_error(flag + " expects a number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                "], got '" + v + "'");
  }
  return x;
}

Args parse(int argc, char** argv) {
  Args a;
  bool have_out = false;
  for (int i = 1; i < argc; ++i) {
    const std::string f = argv[i];
    if (f == "--help" || f == "-h") {
      std::printf(
          "usage: valve-eval --scene FILE|--family FILE --trials N --seed S --out DIR [--config FILE]\n"
          "                  [--targets all|schedule]\n"
          "                  [--angle-deg D] [--jobs J] [--max-sim-s T] [--first-trial K] [--trace]\n"
          "                  [--frames DIR] [--no-latency] [--plots DIR] [--fault NAME]\n"
          "  a trial succeeds when the wheel turned as asked, the controller called the job done, the\n"
          "  arm is back at rest at its looking pose, and neither arm touched anything at any time\n"
          "  --no-latency  camera results reach the core at their capture tick (default: the scene's\n"
          "                camera_latency, drawn per frame)\n"
          "  --fault NAME  frames spoiled on their way to vision, drawn from each trial's seed:\n"
          "                camera_drop_10pct, camera_drop_burst_2s, camera_delay_200ms,\n"
          "                camera_frozen_2s, camera_garbage_10pct, camera_wrong_size_10pct\n"
          "  --family FILE each trial's scene drawn from a scene family by its seed; valves no arm can\n"
          "                do the whole job on or the head cannot see are left out and counted\n");
      std::exit(0);
    }
    if (f == "--trace") {
      a.trace = true;
      continue;
    }
    if (f == "--no-latency") {
      a.latency = false;
      continue;
    }
    if (i + 1 >= argc) usage_error("missing value after " + f);
    const std::string v = argv[++i];
    if (f == "--frames") {
      a.frames = v;
    } else if (f == "--plots") {
      a.plots = v;
    } else if (f == "--scene") {
      a.scene = v;
    } else if (f == "--family") {
      a.family = v;
    } else if (f == "--config") {
      a.config = v;
    } else if (f == "--out") {
      a.out = v;
      have_out = true;
    } else if (f == "--trials") {
      a.trials = to_long(f, v, 1, 100000);
    } else if (f == "--first-trial") {
      a.first_trial = to_long(f, v, 1, 100000);
    } else if (f == "--seed") {
      a.seed = to_long(f, v, 0, 2147483647L);
    } else if (f == "--targets") {
      if (v != "all" && v != "schedule") usage_error("--targets expects all or schedule, got '" + v + "'");
      a.targets = v;
    } else if (f == "--angle-deg") {
      a.angle_deg = to_double(f, v, 1.0, 360.0);
    } else if (f == "--jobs") {
      a.jobs = to_long(f, v, 1, 64);
    } else if (f == "--max-sim-s") {
      a.max_sim_s = to_double(f, v, 1.0, 1e6);
    } else if (f == "--fault") {
      const auto faults = valved::camera_fault_named(v);
      if (!faults) {
        std::string known;
        for (const std::string& n : valved::camera_fault_names()) known += " " + n;
        usage_error("unknown fault '" + v + "' (known:" + known + ")");
      }
      a.fault = v;
      a.camera_faults = *faults;
    } else {
      usage_error("unknown option '" + f + "'");
    }
  }
  if (!have_out) usage_error("--out DIR is required");
  return a;
}

struct Row {
  long trial = 0;
  long seed = 0;
  valved::TrialResult result;
  valved::TrialConditions conditions;
  int drawn_valves = 0;
  int excluded_unreachable = 0;
  int excluded_unseen = 0;
  std::string error;  ///< the trial could not be set up (a family that drew nothing usable)
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    o += c;
  }
  return o;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

// The scene family's exclusion test from the procedure the trials run.
sim::TaskCheckParams task_check_params(const valved::Config& c) {
  sim::TaskCheckParams p;
  p.standoff_m = c.procedure.approach_standoff_m;
  p.insertion_depth_m = c.procedure.insertion_depth_m;
  p.turn_margin_rad = c.procedure.turn_play_rad + c.procedure.max_turn_extra_rad;
  p.head_sweep_min_rad = c.procedure.head_sweep_min_rad;
  p.head_sweep_max_rad = c.procedure.head_sweep_max_rad;
  p.head_camera = c.cameras.head;
  return p;
}

valved::TrialConditions conditions_of(const sim::Scene& s, int target, const std::string& colour) {
  valved::TrialConditions t;
  int flat = 0;
  for (const sim::Panel& panel : s.panels) {
    for (const sim::Valve& v : panel.valves) {
      if (flat++ != target) continue;
      const Eigen::Isometry3d T = panel.T_base_panel * sim::panel_to_valve(v);
      t.known = true;
      t.azimuth_deg = std::atan2(T.translation().y(), T.translation().x()) * 180.0 / M_PI;
      t.height_m = T.translation().z();
      const double c = T.linear().col(2).dot(panel.T_base_panel.linear().col(2));
      t.tilt_deg = std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
    }
  }
  t.led_colour = colour;
  t.haze = s.conditions.haze;
  t.placement_error_mm = 1000.0 * s.leds.placement_error;
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parse(argc, argv);
  valved::Config config;
  kinematics::RobotDescription robot;
  sim::Scene scene;
  sim::SceneFamily family;
  const bool from_family = !args.family.empty();
  try {
    config = valved::load_config(args.config);
    robot = valved::load_robot(config);
    if (from_family) {
      family = valved::load_family(args.family, robot);
      family.turn_rad = args.angle_deg * M_PI / 180.0;
      family.check = task_check_params(config);
      scene = family.base;
    } else {
      scene = valved::load_scene(args.scene, robot);
    }
  } catch (const valved::ConfigError& e) {
    std::fprintf(stderr, "valve-eval: %s\n", e.what());
    return kExitUsage;
  }
  std::error_code ec;
  std::filesystem::create_directories(args.out, ec);
  if (ec || !std::filesystem::is_directory(args.out)) {
    std::fprintf(stderr, "valve-eval: cannot create output directory '%s'\n", args.out.c_str());
    return kExitUsage;
  }
  const int valves = sim::valve_count(scene);
  if (valves == 0 && !from_family) {
    std::fprintf(stderr, "valve-eval: %s: the scene has no valves\n", args.scene.c_str());
    return kExitUsage;
  }
  cv::setNumThreads(1);  // trials run in parallel instead

  std::vector<Row> rows(static_cast<std::size_t>(args.trials));
  std::atomic<long> next{0};
  std::atomic<int> plotted_failures{0};
  std::mutex print;
  const auto wall0 = std::chrono::steady_clock::now();
  auto worker = [&]() {
    for (;;) {
      const long slot = next.fetch_add(1);
      if (slot >= args.trials) return;
      // Trial i (0-based) always has seed S + i and valve i mod n, so one can be re-run alone.
      const long i = args.first_trial - 1 + slot;
      Row& row = rows[static_cast<std::size_t>(slot)];
      row.trial = i;
      row.seed = args.seed + i;
      sim::Scene s;
      if (from_family) {
        try {
          sim::FamilyDraw d = sim::draw_scene(family, robot, static_cast<std::uint64_t>(row.seed));
          row.drawn_valves = d.drawn_valves;
          row.excluded_unreachable = d.excluded_unreachable;
          row.excluded_unseen = d.excluded_unseen;
          row.conditions = conditions_of(d.scene, d.target, d.led_colour);
          s = std::move(d.scene);
          s.schedule.front().timeout_s = args.max_sim_s;
        } catch (const std::exception& e) {
          row.error = e.what();
          std::lock_guard<std::mutex> lock(print);
          std::fprintf(stderr, "trial %ld seed %ld: %s\n", i + 1, row.seed, e.what());
          continue;
        }
      } else {
        s = sim::randomize_scene(scene, static_cast<std::uint64_t>(row.seed));
      }
      if (args.targets == "all" && !from_family) {
        // Every valve in turn, both directions: trial i turns valve i mod n.
        sim::OperatorCommand c;
        c.at_s = 0.0;
        c.valve = static_cast<int>(i % valves);
        c.direction = (i / valves) % 2 == 0 ? kinematics::Direction::kClockwise
                                            : kinematics::Direction::kCounterClockwise;
        c.angle = args.angle_deg * M_PI / 180.0;
        c.timeout_s = args.max_sim_s;
        s.schedule = {c};
      }
      if (!from_family && !s.schedule.empty())
        row.conditions = conditions_of(s, s.schedule.front().valve, "scene");
      valved::LockstepRunner runner(config, robot, s, static_cast<std::uint64_t>(row.seed));
      valved::RunOptions opt;
      opt.max_sim_time_s = args.max_sim_s;
      opt.vision_latency = args.latency;
      opt.camera_faults = args.camera_faults;
      if (!args.frames.empty()) {
        std::filesystem::create_directories(args.frames);
        opt.on_frame = [&, last = std::array<double, 3>{-10, -10, -10}](
                           double t, int cam, const cv::Mat& img, const fsm::CameraObservation& o) mutable {
          if (t - last[cam] < 1.0) return;
          last[cam] = t;
          char name[256];
          std::snprintf(name, sizeof name, "%s/t%ld_%06.2f_c%d_%s.png", args.frames.c_str(), i + 1, t, cam,
                        o.lit_sets == 1 ? "found" : "none");
          cv::imwrite(name, img);
        };
      }
      if (args.trace) {
        opt.on_diagnostic = [&](double t, const std::string& line) {
          std::lock_guard<std::mutex> lock(print);
          std::fprintf(stderr, "  [trial %ld] t=%7.2f %s\n", i + 1, t, line.c_str());
        };
        opt.on_transition = [&](double t, const fsm::Transition& tr, const fsm::ControlCore& core) {
          std::lock_guard<std::mutex> lock(print);
          const auto& m = core.machine();
          std::fprintf(stderr, "  [trial %ld] t=%7.2f %s -> %s (%s) arm=%s theta=%.3f head=%.3f\n", i + 1, t,
                       fsm::to_string(tr.from), fsm::to_string(tr.to), fsm::to_string(tr.reason),
                       m.active_arm() == kinematics::Side::kLeft ? "left" : "right", m.theta(), 0.0);
        };
      }
      valved::TrialTrace trace;
      if (!args.plots.empty()) {
        auto traced = opt.on_transition;
        opt.on_transition = [&trace, traced](double t, const fsm::Transition& tr,
                                             const fsm::ControlCore& core) {
          trace.transitions.emplace_back(t, fsm::to_string(tr.to));
          if (traced) traced(t, tr, core);
        };
        opt.on_tick = [&trace](double t, const fsm::CoreOutputs& out, const fsm::ControlCore& core) {
          valved::TraceSample x;
          x.t = t;
          const int a = static_cast<int>(core.machine().active_arm());
          for (int i = 0; i < 3; ++i) {
            x.e_p_m[i] = out.status.error[i];
            x.e_o[i] = out.status.error[3 + i];
          }
          for (int j = 0; j < 7; ++j) {
            x.u[j] = out.status.u[j];
            x.u_opt[j] = out.status.u_opt[j];
            x.qdot[j] = out.qdot[a][j];
          }
          trace.ticks.push_back(std::move(x));
        };
        opt.on_estimate = [&trace](double t, const Eigen::Vector3d& est, const Eigen::Vector3d& truth,
                                   double n) {
          trace.estimates.push_back(
              {t, {est.x(), est.y(), est.z()}, {truth.x(), truth.y(), truth.z()}, n * 180.0 / M_PI});
        };
      }
      row.result = runner.run(opt);
      if (!args.plots.empty() &&
          (slot == 0 || (!row.result.all_succeeded && plotted_failures.fetch_add(1) < 10))) {
        // Fig. 12-14 of the paper for the run's first trial and its first failures.
        char title[160];
        std::snprintf(title, sizeof title, "trial %ld (seed %ld): %s", i + 1, row.seed,
                      row.result.all_succeeded ? "success" : "failure");
        trace.title = title;
        try {
          (void)valved::write_trial_plots(args.plots, "trial-" + std::to_string(i + 1), trace);
        } catch (const valved::PlotError& e) {
          std::lock_guard<std::mutex> lock(print);
          std::fprintf(stderr, "valve-eval: plots of trial %ld: %s\n", i + 1, e.what());
        }
      }
      std::lock_guard<std::mutex> lock(print);
      for (const auto& o : row.result.commands) {
        std::fprintf(
            stderr,
            "trial %ld seed %ld %s %s %.0f deg: %s%s%s (%.1f mm, %.2f deg, turned %.1f deg%s%s) sim %.1f s "
            "wall %.1f s\n",
            i + 1, row.seed, o.valve.c_str(), o.direction.c_str(), o.angle_deg,
            o.success ? "success" : "FAILED", o.success ? "" : ": ", o.reason.c_str(), o.position_error_mm,
            o.normal_error_deg, o.turned_deg, o.first_collision.empty() ? "" : ", first collision ",
            o.first_collision.c_str(), row.result.sim_time_s, row.result.wall_time_s);
      }
    }
  };
  std::vector<std::thread> threads;
  for (long j = 0; j < args.jobs; ++j) threads.emplace_back(worker);
  for (auto& th : threads) th.join();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  long successes = 0, collision_trials = 0, collisions_after_turn = 0;
  long unsafe_speed = 0, unsafe_accel = 0, unsafe_position = 0, frames_faulted = 0;
  double sim_time = 0.0;
  std::map<std::string, long> failures;
  std::vector<double> pos, nrm, base_pos, entry_offset, entry_tilt, clearance, latency;
  long drawn_valves = 0, excluded_unreachable = 0, excluded_unseen = 0, not_drawn = 0;
  for (const Row& r : rows) {
    drawn_valves += r.drawn_valves;
    excluded_unreachable += r.excluded_unreachable;
    excluded_unseen += r.excluded_unseen;
    if (!r.error.empty()) {
      ++not_drawn;
      ++failures["no_usable_draw"];
      continue;
    }
    sim_time += r.result.sim_time_s;
    unsafe_speed += r.result.unsafe.speed;
    unsafe_accel += r.result.unsafe.accel;
    unsafe_position += r.result.unsafe.position;
    frames_faulted += static_cast<long>(r.result.frames_faulted);
    clearance.push_back(1000.0 * r.result.arm_clearance_m);
    latency.insert(latency.end(), r.result.vision_latency_s.begin(), r.result.vision_latency_s.end());
    const bool ok = r.result.all_succeeded;
    if (r.result.collisions > 0) {
      ++collision_trials;
      if (r.result.first_collision_after_turn) ++collisions_after_turn;
    }
    for (const auto& o : r.result.commands) {
      if (!o.success) ++failures[o.reason];
      if (o.estimated) {
        pos.push_back(o.position_error_mm);
        nrm.push_back(o.normal_error_deg);
        base_pos.push_back(o.base_position_error_mm);
      }
      if (o.entered) {
        entry_offset.push_back(o.entry_offset_mm);
        entry_tilt.push_back(o.entry_tilt_deg);
      }
    }
    successes += ok ? 1 : 0;
  }

  const std::filesystem::path dir(args.out);
  {
    std::ofstream f(dir / "trials.csv");
    f << "trial,seed,target,direction,angle_deg,outcome,reason,arm,position_error_mm,normal_error_deg,"
         "base_position_error_mm,turned_deg,collisions,collision_after_turn,sim_time_s,entry_offset_mm,entry_"
         "tilt_deg,"
         "arm_clearance_mm,excluded_unreachable,excluded_unseen,azimuth_deg,height_m,tilt_deg,led_colour,"
         "haze,"
         "placement_error_mm\n";
    for (const Row& r : rows) {
      for (const auto& o : r.result.commands) {
        f << r.trial + 1 << ',' << r.seed << ',' << csv_field(o.valve) << ',' << o.direction << ','
          << o.angle_deg << ',' << (o.success ? "success" : "failure") << ',' << csv_field(o.reason) << ','
          << o.arm << ',' << (o.estimated ? std::to_string(o.position_error_mm) : "") << ','
          << (o.estimated ? std::to_string(o.normal_error_deg) : "") << ','
          << (o.estimated ? std::to_string(o.base_position_error_mm) : "") << ',' << o.turned_deg << ','
          << o.collisions << ',' << (o.collision_after_turn ? 1 : 0) << ',' << r.result.sim_time_s << ','
          << (o.entered ? std::to_string(o.entry_offset_mm) : "") << ','
          << (o.entered ? std::to_string(o.entry_tilt_deg) : "") << ',' << 1000.0 * r.result.arm_clearance_m
          << ',' << r.excluded_unreachable << ',' << r.excluded_unseen << ',' << r.conditions.azimuth_deg
          << ',' << r.conditions.height_m << ',' << r.conditions.tilt_deg << ','
          << csv_field(r.conditions.led_colour) << ',' << r.conditions.haze << ','
          << r.conditions.placement_error_mm << '\n';
      }
    }
    if (!f) {
      std::fprintf(stderr, "valve-eval: cannot write %s\n", (dir / "trials.csv").c_str());
      return 1;
    }
  }
  auto stats = [](const std::vector<double>& v) {
    char b[160];
    std::snprintf(b, sizeof b, "{\"median\": %.4f, \"p95\": %.4f, \"max\": %.4f, \"count\": %zu}",
                  quantile(v, 0.5), quantile(v, 0.95),
                  v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()), v.size());
    return std::string(b);
  };
  // A clearance's tail is its low end.
  auto low_stats = [](const std::vector<double>& v) {
    char b[160];
    std::snprintf(b, sizeof b, "{\"min\": %.4f, \"p05\": %.4f, \"median\": %.4f, \"count\": %zu}",
                  v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()), quantile(v, 0.05),
                  quantile(v, 0.5), v.size());
    return std::string(b);
  };
  {
    std::ofstream f(dir / "summary.json");
    f << "{\n  \"scene\": \"" << json_escape(from_family ? std::string() : args.scene)
      << "\",\n  \"family\": \"" << json_escape(args.family) << "\",\n  \"seed\": " << args.seed
      << ",\n  \"trials\": " << args.trials << ",\n  \"successes\": " << successes
      << ",\n  \"success_rate\": " << static_cast<double>(successes) / static_cast<double>(args.trials)
      << ",\n  \"collision_trials\": " << collision_trials
      << ",\n  \"collisions_after_turn\": " << collisions_after_turn << ",\n  \"fault\": \""
      << json_escape(args.fault) << "\",\n  \"frames_faulted\": " << frames_faulted
      << ",\n  \"unsafe_commands\": " << unsafe_speed + unsafe_accel + unsafe_position
      << ",\n  \"unsafe_speed\": " << unsafe_speed << ",\n  \"unsafe_accel\": " << unsafe_accel
      << ",\n  \"unsafe_position\": " << unsafe_position << ",\n  \"drawn_valves\": " << drawn_valves
      << ",\n  \"excluded_unreachable\": " << excluded_unreachable
      << ",\n  \"excluded_unseen\": " << excluded_unseen << ",\n  \"not_drawn\": " << not_drawn
      << ",\n  \"failures\": {";
    bool first = true;
    for (const auto& [k, n] : failures) {
      f << (first ? "" : ", ") << "\"" << json_escape(k) << "\": " << n;
      first = false;
    }
    f << "},\n  \"position_error_mm\": " << stats(pos) << ",\n  \"normal_error_deg\": " << stats(nrm)
      << ",\n  \"base_position_error_mm\": " << stats(base_pos)
      << ",\n  \"entry_offset_mm\": " << stats(entry_offset)
      << ",\n  \"entry_tilt_deg\": " << stats(entry_tilt)
      << ",\n  \"arm_clearance_mm\": " << low_stats(clearance)
      << ",\n  \"vision_latency_s\": " << stats(latency) << ",\n  \"sim_time_s\": " << sim_time
      << ",\n  \"wall_time_s\": " << wall
      << ",\n  \"speedup_vs_real_time\": " << (wall > 0 ? sim_time / wall : 0.0)
      << ",\n  \"jobs\": " << args.jobs << "\n}\n";
    if (!f) {
      std::fprintf(stderr, "valve-eval: cannot write %s\n", (dir / "summary.json").c_str());
      return 1;
    }
  }
  std::vector<valved::TrialConditions> conditions;
  std::vector<bool> succeeded;
  for (const Row& r : rows) {
    conditions.push_back(r.conditions);
    succeeded.push_back(r.error.empty() && r.result.all_succeeded);
  }
  const std::vector<valved::ConditionBin> bins = valved::bin_conditions(conditions, succeeded);
  {
    std::ofstream f(dir / "by_condition.csv");
    f << valved::condition_csv(bins);
    if (!f) {
      std::fprintf(stderr, "valve-eval: cannot write %s\n", (dir / "by_condition.csv").c_str());
      return 1;
    }
  }
  try {
    // Beside the CSV unless plots have their own directory.
    (void)valved::write_condition_plots(args.plots.empty() ? args.out : args.plots, bins, args.trials,
                                        successes);
  } catch (const valved::PlotError& e) {
    std::fprintf(stderr, "valve-eval: %s\n", e.what());
    if (!args.plots.empty()) return 1;  // asked for: a missing figure is an error
  }
  if (!args.plots.empty()) {
    std::vector<valved::RunEstimate> estimates;
    for (const Row& r : rows) {
      for (const auto& o : r.result.commands) {
        if (o.estimated)
          estimates.push_back({r.trial + 1, o.position_error_mm, o.normal_error_deg, o.success});
      }
    }
    try {
      (void)valved::write_run_plots(args.plots, failures, args.trials, successes, estimates);
    } catch (const valved::PlotError& e) {
      std::fprintf(stderr, "valve-eval: %s\n", e.what());
      return 1;
    }
  }
  std::fprintf(stderr,
               "valve-eval: %ld/%ld trials succeeded (%.1f%%), sim %.0f s in %.0f s wall (%.1fx); wrote %s\n",
               successes, args.trials, 100.0 * successes / args.trials, sim_time, wall,
               wall > 0 ? sim_time / wall : 0.0, args.out.c_str());
  return 0;
}
