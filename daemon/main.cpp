// valved: the valve-manipulation controller daemon.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <exception>
#include <memory>
#include <optional>
#include <string>

#include <signal.h>

#include "daemon/backends/camera/backend_opencv_camera.hpp"
#include "daemon/backends/camera/dds_camera.hpp"
#include "daemon/backends/dds/backend_dds_robot.hpp"
#include "daemon/backends/sim/backend_sim.hpp"
#include "daemon/backends/sim/sim_mapping.hpp"
#include "daemon/config/config.hpp"
#include "daemon/config/config_error.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "daemon/drivers/daemon_runtime.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

void usage(std::FILE* to) {
  std::fprintf(
      to,
      "usage: valved [--config FILE] [--demo] [--loop-schedule] [--frames DIR] [--max-time S]\n"
      "              [--time-scale X] [--scene FILE] [--seed N] [--no-dds] [--quiet]\n"
      "       valved --check-config FILE   validate FILE and print the effective configuration\n"
      "  --demo          run the scene's operator schedule; exit 0 only if every valve was turned by a\n"
      "                  job the controller called done, with no collision and both arms at rest\n"
      "  --loop-schedule simulator only: play the schedule again each time it is over (soak); with\n"
      "                  --demo the run ends at --max-time and passes if no job failed or timed out\n"
      "                  and nothing collided\n"
      "  --frames DIR    save annotated camera frames (LEDs, the ROI band of Fig. 8) into DIR\n"
      "  --max-time S    stop after S wall seconds (the demo then fails)\n"
      "  --time-scale X  simulator only: X simulated seconds per wall second (tests)\n"
      "  --scene FILE    simulator scene instead of backend.scene\n"
      "  --no-dds        no DDS endpoint (no operator commands but the schedule)\n");
}

struct Args {
  std::string config = "etc/valved.yaml";
  bool check_only = false;
  bool demo = false;
  bool loop_schedule = false;
  bool dds = true;
  bool quiet = false;
  std::string frames;
  std::string scene;
  double max_time_s = 0.0;
  double time_scale = 0.0;  // 0: from the config
  long seed = -1;           // -1: from the config
};

bool parse_number(const char* text, double lo, double& out) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0' || !std::isfinite(v) || v < lo) return false;
  out = v;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string f = argv[i];
    const bool has_value = i + 1 < argc;
    double v = 0.0;
    if ((f == "--check-config" || f == "--config") && has_value) {
      a.check_only = a.check_only || f == "--check-config";
      a.config = argv[++i];
    } else if (f == "--demo") {
      a.demo = true;
    } else if (f == "--loop-schedule") {
      a.loop_schedule = true;
    } else if (f == "--no-dds") {
      a.dds = false;
    } else if (f == "--quiet") {
      a.quiet = true;
    } else if (f == "--frames" && has_value) {
      a.frames = argv[++i];
    } else if (f == "--scene" && has_value) {
      a.scene = argv[++i];
    } else if (f == "--max-time" && has_value && parse_number(argv[i + 1], 0.0, v)) {
      a.max_time_s = v;
      ++i;
    } else if (f == "--time-scale" && has_value && parse_number(argv[i + 1], 0.01, v) && v <= 100.0) {
      a.time_scale = v;
      ++i;
    } else if (f == "--seed" && has_value && parse_number(argv[i + 1], 0.0, v)) {
      a.seed = static_cast<long>(v);
      ++i;
    } else if (f == "--help" || f == "-h") {
      usage(stdout);
      return kExitOk;
    } else {
      std::fprintf(stderr, "valved: bad argument '%s'\n", f.c_str());
      usage(stderr);
      return kExitUsage;
    }
  }

  // SIGTERM and SIGINT are taken synchronously by the main thread (sigtimedwait), so every
  // thread started below inherits them blocked and no handler runs inside a real-time cycle.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  try {
    valved::Config config = valved::load_config(a.config);
    if (a.check_only) {
      std::fputs(valved::to_yaml(config).c_str(), stdout);
      return kExitOk;
    }
    if (a.time_scale > 0.0) config.backend.time_scale = a.time_scale;
    if (a.seed >= 0) config.backend.seed = a.seed;
    const bool on_robot = config.backend.kind == "dds";
    if (on_robot && (a.demo || a.loop_schedule || a.time_scale > 0.0)) {
      std::fprintf(stderr,
                   "valved: --demo, --loop-schedule and --time-scale need backend.kind sim (a robot runs "
                   "in real time)\n");
      return kExitUsage;
    }
    if (a.demo && a.loop_schedule && a.max_time_s <= 0.0) {
      std::fprintf(stderr, "valved: --demo --loop-schedule needs --max-time (the schedule never ends)\n");
      return kExitUsage;
    }
    const kinematics::RobotDescription robot = valved::load_robot(config);
    // With the robot over DDS the scene file is the plant's valve layout (the names operators use).
    const sim::Scene scene = valved::load_scene(a.scene.empty() ? config.backend.scene : a.scene, robot);
    const valved::DaemonClock clock(on_robot ? 1.0 : config.backend.time_scale);

    const std::array<const valved::CameraConfig*, 3> cams{&config.cameras.head, &config.cameras.left_hand,
                                                          &config.cameras.right_hand};
    std::optional<valved::DdsCameras> dds_cameras;  // device dds: one participant and camera request
    // A simulated camera renders the simulator's world: on a robot there is none to render.
    static const char* const kCameraKeys[3] = {"head", "left_hand", "right_hand"};
    for (int c = 0; c < 3; ++c) {
      const valved::CameraConfig& cc = *cams[static_cast<std::size_t>(c)];
      if (on_robot && cc.enabled && cc.device == "sim") {
        throw valved::ConfigError(
            a.config, 0, std::string("cameras.") + kCameraKeys[c] + ".device",
            "sim needs backend.kind: sim (a robot's cameras are dds or a capture device)");
      }
    }
    std::unique_ptr<valved::SimBackend> sim;
    if (!on_robot) {
      sim = std::make_unique<valved::SimBackend>(config, robot, scene,
                                                 static_cast<std::uint64_t>(config.backend.seed), clock);
      sim->loop_schedule(a.loop_schedule);
    }
    valved::SimBackend* sim_ptr = sim.get();
    valved::DaemonBackends backends;
    for (int c = 0; c < 3; ++c) {
      const valved::CameraConfig& cc = *cams[static_cast<std::size_t>(c)];
      if (!cc.enabled) continue;
      const auto id = static_cast<fsm::CameraId>(c);
      if (cc.device == "dds" && !dds_cameras) dds_cameras.emplace(config, clock);
      std::unique_ptr<valved::CameraBackend>& cam = backends.cameras[static_cast<std::size_t>(c)];
      if (cc.device == "sim") {
        cam = sim->camera(id);
      } else if (cc.device == "dds") {
        cam = dds_cameras->camera(id);
      } else {
        cam = std::make_unique<valved::OpenCvCamera>(cc, clock);
      }
    }
    if (!on_robot) {
      backends.robot = std::move(sim);
    } else {
      backends.robot = std::make_unique<valved::DdsRobotBackend>(config, robot, clock);
    }

    valved::DaemonOptions options;
    options.dds = a.dds;
    options.print = !a.quiet;
    options.frames_dir = a.frames;
    options.demo = a.demo;
    options.loop_schedule = a.loop_schedule;
    options.max_wall_s = a.max_time_s;
    if (sim_ptr != nullptr) options.schedule_progress = [sim_ptr] { return sim_ptr->schedule_progress(); };

    valved::Daemon daemon(config, robot, valved::valve_names(scene), std::move(backends), clock,
                          std::move(options));
    daemon.start();
    std::printf("valved: running (%s backend, scene %s, time scale %.2f, control period %.0f ms%s)\n",
                config.backend.kind.c_str(), scene.name.c_str(), config.backend.time_scale,
                config.control.period_s * 1e3, a.dds ? ", DDS on loopback" : "");
    std::fflush(stdout);

    int signal_number = 0;
    while (!daemon.finished()) {
      const timespec wait{0, 20'000'000};
      const int s = sigtimedwait(&signals, nullptr, &wait);
      if (s > 0) {
        signal_number = s;
        break;
      }
    }
    const valved::DaemonReport r = daemon.stop();
    std::printf("valved: stopped%s%s; last command max |v| %.6f rad/s (%s)\n", signal_number ? " on " : "",
                signal_number ? strsignal(signal_number) : "", r.last_command.max_abs(),
                r.last_command.max_abs() == 0.0 ? "zero velocity" : "NOT ZERO");
    std::printf("valved: control loop: %s\n", rt::describe(r.loop).c_str());
    static constexpr const char* kCameraNames[] = {"head", "left hand", "right hand"};
    for (std::size_t c = 0; c < r.vision_latency.size(); ++c) {
      const valved::VisionLatencySnapshot& v = r.vision_latency[c];
      if (v.results == 0) continue;
      std::printf("valved: %s camera: %llu results, capture to use p50 %.1f ms, p99 %.1f ms\n",
                  kCameraNames[c], static_cast<unsigned long long>(v.results), v.p50_ms, v.p99_ms);
    }
    for (std::size_t c = 0; c < r.camera_counters.size(); ++c) {
      if (!r.camera_counters[c].empty())
        std::printf("valved: %s camera: %s\n", kCameraNames[c], r.camera_counters[c].c_str());
    }
    if (!r.frames_dir.empty())
      std::printf("valved: %d annotated frames saved in %s\n", r.frames_saved, r.frames_dir.c_str());
    if (a.demo && a.loop_schedule) {
      // A looping schedule is cut at --max-time, so the job under way then is neither counted nor
      // failed; every job judged before must have succeeded, without contact.
      const valved::ScheduleProgress& p = r.progress;
      const bool ok =
          r.timed_out && r.jobs_succeeded > 0 && r.jobs_failed == 0 && p.timed_out == 0 && p.collisions == 0;
      std::printf(
          "demo: %s: looping schedule, %d rounds, %d/%d lit valves turned (%d timed out), control core %d "
          "succeeded %d failed, %d transitions%s, collisions %d\n",
          ok ? "PASS" : "FAIL", p.rounds, p.done, p.lit, p.timed_out, r.jobs_succeeded, r.jobs_failed,
          r.transitions, r.timed_out ? "" : ", ended before --max-time", p.collisions);
      std::fflush(stdout);
      return ok ? kExitOk : kExitFailure;
    }
    if (a.demo) {
      // Every scheduled valve turned, by a job the controller itself called done, no contact of
      // either arm at any time, and both arms still at the end.
      const valved::ScheduleProgress& p = r.progress;
      const bool ok = r.finished_by_demo && p.done == p.total && r.jobs_failed == 0 &&
                      r.jobs_succeeded == p.total && p.collisions == 0 && p.arms_at_rest;
      std::printf(
          "demo: %s: %d/%d scheduled valves turned (%d timed out), control core %d succeeded %d failed, "
          "%d transitions, arms %s%s, collisions %d\n",
          ok ? "PASS" : "FAIL", p.done, p.total, p.timed_out, r.jobs_succeeded, r.jobs_failed, r.transitions,
          p.arms_at_rest ? "at rest" : "MOVING", r.timed_out ? ", stopped at --max-time" : "", p.collisions);
      std::fflush(stdout);
      return ok ? kExitOk : kExitFailure;
    }
    std::fflush(stdout);
    return kExitOk;
  } catch (const valved::ConfigError& e) {
    std::fprintf(stderr, "valved: %s\n", e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "valved: %s\n", e.what());
    return kExitFailure;
  }
}
