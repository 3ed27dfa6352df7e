// valve-simbot: the simulator as a robot process of its own, on Baxter's DDS topics (the ones
// its ROS 2 bridge publishes; docs/dds-robot.md). Run valved with backend.kind: dds beside it.
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <exception>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <signal.h>

#include "daemon/backends/camera/image_server.hpp"
#include "daemon/backends/sim/sim_mapping.hpp"
#include "daemon/config/config.hpp"
#include "daemon/config/config_error.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "daemon/dds/dds_client.hpp"
#include "daemon/simbot/simbot.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

void usage(std::FILE* to) {
  std::fprintf(
      to,
      "usage: valve-simbot [--config FILE] [--scene FILE] [--seed N] [--max-time S] [--report FILE]\n"
      "                    [--operator] [--estop-at S | --estop-when-turning DEG] [--estop-for D]\n"
      "                    [--nan-at S] [--jump-at S]\n"
      "                    [--silent-at S --silent-for D]\n"
      "  --config FILE   the daemon's config: robot model, cameras, dds, backend.topics\n"
      "  --scene FILE    the world (default backend.scene); --seed N its draw (default backend.seed)\n"
      "  --max-time S    exit after S seconds (default: until SIGTERM or SIGINT)\n"
      "  --report FILE   also write the world's verdict (JSON, with motion_t: when each command\n"
      "                  that moves something came) there at exit\n"
      "  --operator      send the scene schedule's lit valves to the daemon as targets over DDS\n"
      "  --no-cameras    serve no camera images (by default each enabled camera's Image_ topic,\n"
      "                  streamed while the daemon requests it, two at most)\n"
      "  --exit-when-done  exit once every scheduled valve is judged and both arms rest (2 s)\n"
      "  --estop-at S    the e-stop at S s; --estop-for D: released and re-enabled D s later\n"
      "  --estop-when-turning DEG  the e-stop once a wheel of this world has turned DEG from its\n"
      "                  start (mid-turn); --estop-for D as above\n"
      "  --nan-at S      one joint state with a NaN at S s; --jump-at S: one with left_s0 0.5 rad off\n"
      "  --silent-at S --silent-for D   no joint states from S s for D s\n"
      "SIGUSR1 presses the e-stop, the next one releases it (and enables the robot).\n"
      "Times are seconds since start. At exit it prints 'valve-simbot: verdict {JSON}'.\n");
}

bool parse_number(const char* text, double lo, double& out) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0' || !std::isfinite(v) || v < lo) return false;
  out = v;
  return true;
}

/// The scene schedule's "valve lit" events, sent to the daemon as an operator would.
void forward_operator(valved::SimBot& bot, const valved::Config& config, const valved::ValveNames& names,
                      const std::atomic<bool>& stop) {
  try {
    valved::DdsClient client(config.dds);
    while (!stop.load()) {
      fsm::Command c;
      if (!bot.world().poll_operator(c) || c.kind != fsm::CommandKind::kTarget) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      valved::Command d;
      d.id = valved::DdsClient::new_command_id();
      d.kind = valved::CommandKind::kTarget;
      for (int i = 0; i < c.job_count && i < static_cast<int>(valved::kMaxValveTargets); ++i) {
        const fsm::Job& j = c.jobs[static_cast<std::size_t>(i)];
        valved::ValveTarget& t = d.targets[d.target_count++];
        t.valve.assign(names.name(j.valve));
        t.direction = j.direction;
        t.angle_rad = j.angle_rad;
      }
      const valved::CommandReply r = client.send(config.dds.robot_id, d, 30.0);
      std::printf("valve-simbot: operator: target %s: %s%s%s\n", d.targets[0].valve.c_str(),
                  r.outcome == valved::CommandOutcome::kAccepted   ? "accepted"
                  : r.outcome == valved::CommandOutcome::kRejected ? "rejected"
                                                                   : "no daemon",
                  r.reason.empty() ? "" : ": ", r.reason.c_str());
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "valve-simbot: operator: %s\n", e.what());
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path = "etc/valved.yaml";
  std::string scene_path;
  std::string report_path;
  long seed = -1;
  double max_time_s = 0.0;
  bool operator_on = false;
  bool cameras_on = true;
  bool exit_when_done = false;
  valved::SimBotOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string f = argv[i];
    const bool has_value = i + 1 < argc;
    double v = 0.0;
    auto number = [&](double lo, double& out) {
      if (!has_value || !parse_number(argv[i + 1], lo, v)) return false;
      out = v;
      ++i;
      return true;
    };
    if (f == "--config" && has_value) {
      config_path = argv[++i];
    } else if (f == "--scene" && has_value) {
      scene_path = argv[++i];
    } else if (f == "--report" && has_value) {
      report_path = argv[++i];
    } else if (f == "--seed" && number(0.0, v)) {
      seed = static_cast<long>(v);
    } else if (f == "--no-cameras") {
      cameras_on = false;
    } else if (f == "--operator") {
      operator_on = true;
    } else if (f == "--exit-when-done") {
      exit_when_done = true;
    } else if ((f == "--max-time" && number(0.0, max_time_s)) ||
               (f == "--estop-at" && number(0.0, o.estop_at_s)) ||
               (f == "--estop-for" && number(0.0, o.estop_for_s)) ||
               (f == "--estop-when-turning" && number(0.0, o.estop_when_turning_deg)) ||
               (f == "--nan-at" && number(0.0, o.nan_at_s)) ||
               (f == "--jump-at" && number(0.0, o.jump_at_s)) ||
               (f == "--silent-at" && number(0.0, o.silent_at_s)) ||
               (f == "--silent-for" && number(0.0, o.silent_for_s))) {
    } else if (f == "--help" || f == "-h") {
      usage(stdout);
      return kExitOk;
    } else {
      std::fprintf(stderr, "valve-simbot: bad argument '%s'\n", f.c_str());
      usage(stderr);
      return kExitUsage;
    }
  }

  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGUSR1);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  try {
    const valved::Config config = valved::load_config(config_path);
    const kinematics::RobotDescription robot = valved::load_robot(config);
    const sim::Scene scene =
        valved::load_scene(scene_path.empty() ? config.backend.scene : scene_path, robot);
    valved::SimBot bot(config, robot, scene,
                       static_cast<std::uint64_t>(seed >= 0 ? seed : config.backend.seed), o);

    bot.start();
    // The cameras as Baxter's driver serves them: sensor_msgs Image_ on each enabled camera's topic,
    // rendered from this world, streamed only while the daemon asks (two at most).
    std::unique_ptr<valved::DdsParticipant> image_participant;
    std::vector<std::unique_ptr<valved::ImageServer>> image_servers;
    if (cameras_on) {
      image_participant = std::make_unique<valved::DdsParticipant>(config.dds);
      const std::array<const valved::CameraConfig*, 3> cams{&config.cameras.head, &config.cameras.left_hand,
                                                            &config.cameras.right_hand};
      for (int c = 0; c < 3; ++c) {
        const valved::CameraConfig& cc = *cams[static_cast<std::size_t>(c)];
        if (!cc.enabled) continue;
        const auto id = static_cast<fsm::CameraId>(c);
        image_servers.push_back(std::make_unique<valved::ImageServer>(*image_participant, id, cc.topic,
                                                                      bot.world().camera(id), bot.clock(),
                                                                      config.cameras.request_topic));
        image_servers.back()->start();
      }
    }
    std::atomic<bool> stop_operator{false};
    std::thread op;
    if (operator_on) {
      op = std::thread([&] { forward_operator(bot, config, valved::valve_names(scene), stop_operator); });
    }
    std::printf("valve-simbot: running (scene %s, seed %ld, joint states at %.0f Hz on %s)\n",
                scene.name.c_str(), seed >= 0 ? seed : config.backend.seed, o.publish_rate_hz,
                config.backend.topics.joint_states.c_str());
    std::fflush(stdout);

    const auto started = std::chrono::steady_clock::now();
    double next_check_s = 0.0, done_since_s = -1.0;
    int signal_number = 0;
    while (true) {
      const timespec wait{0, 20'000'000};
      const int s = sigtimedwait(&signals, nullptr, &wait);
      if (s == SIGUSR1) {
        bot.set_estop(!bot.estop_pressed());
        std::printf("valve-simbot: e-stop %s\n", bot.estop_pressed() ? "pressed" : "released, robot enabled");
        std::fflush(stdout);
      } else if (s > 0) {
        signal_number = s;
        break;
      }
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      if (max_time_s > 0.0 && elapsed >= max_time_s) break;
      if (exit_when_done && elapsed >= next_check_s) {
        next_check_s = elapsed + 0.25;
        const valved::ScheduleProgress p = bot.world().schedule_progress();
        const bool over = p.total > 0 && p.done + p.timed_out == p.total && p.arms_at_rest;
        done_since_s = over ? (done_since_s < 0.0 ? elapsed : done_since_s) : -1.0;
        if (over && elapsed - done_since_s >= 2.0) break;
      }
    }
    // The last commands the daemon sent are in before the verdict.
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    stop_operator.store(true);
    if (op.joinable()) op.join();
    for (auto& server : image_servers) server->stop();  // their cameras render from the world
    const valved::SimBotReport r = bot.report();
    bot.stop();
    const std::string json = valved::to_json(r);
    std::printf("valve-simbot: stopped%s%s\nvalve-simbot: verdict %s\n", signal_number ? " on " : "",
                signal_number ? strsignal(signal_number) : "", json.c_str());
    std::fflush(stdout);
    if (!report_path.empty()) {
      std::ofstream out(report_path);
      out << valved::to_json(r, true) << "\n";
      if (!out) {
        std::fprintf(stderr, "valve-simbot: cannot write %s\n", report_path.c_str());
        return kExitFailure;
      }
    }
    return kExitOk;
  } catch (const valved::ConfigError& e) {
    std::fprintf(stderr, "valve-simbot: %s\n", e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "valve-simbot: %s\n", e.what());
    return kExitFailure;
  }
}
