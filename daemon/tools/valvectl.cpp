// valvectl: the operator's command line for valved over DDS.
//   valvectl [--config FILE] [--robot ID] [--timeout S] COMMAND ...
// Exit status: 0 accepted (or shown), 3 rejected (reason on stderr), 2 bad usage or no daemon.
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "daemon/config/config.hpp"
#include "daemon/config/config_error.hpp"
#include "daemon/dds/command_text.hpp"
#include "daemon/dds/dds_client.hpp"
#include "daemon/dds/dds_error.hpp"
#include "daemon/dds/dds_status_format.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 2;
constexpr int kExitRejected = 3;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

const char* kUsage =
    "usage: valvectl [--config FILE] [--robot ID] [--timeout S] COMMAND\n"
    "  status [--json]                       one status snapshot\n"
    "  watch [--count N] [--until STATE] [--duration S]\n"
    "                                        a line per transition, with errors and timing\n"
    "  target PANEL/VALVE[:cw|:ccw][:DEG] ...  turn valves, highest priority first\n"
    "  pause | resume | abort | stop\n"
    "  light PANEL/VALVE | darken PANEL/VALVE  (simulator only)\n"
    "  robots                                every valved on the domain\n"
    "  --config FILE  config with the DDS domain (default etc/valved.yaml)\n"
    "  --robot ID     which robot (default: dds.robot_id of the config)\n"
    "  --timeout S    how long to wait for a daemon (default 5)\n"
    "exit: 0 accepted, 3 rejected, 2 bad usage or no daemon\n";

int usage(const std::string& why) {
  std::cerr << "valvectl: " << why << "\n" << kUsage;
  return kExitUsage;
}

bool parse_double(const std::string& s, double& out) {
  return valved::parse_finite_number(s, out);
}

int send(valved::DdsClient& client, const std::string& robot, const valved::Command& c, double timeout_s) {
  const valved::CommandReply r = client.send(robot, c, timeout_s);
  switch (r.outcome) {
    case valved::CommandOutcome::kAccepted:
      std::cout << robot << ": " << valved::command_to_text(c) << ": accepted\n";
      return kExitOk;
    case valved::CommandOutcome::kRejected:
      std::cerr << robot << ": " << valved::command_to_text(c) << ": rejected: " << r.reason << "\n";
      return kExitRejected;
    case valved::CommandOutcome::kNoDaemon:
      break;
  }
  std::cerr << "valvectl: " << r.reason << "\n";
  return kExitUsage;
}

int run(int argc, char** argv) {
  std::string config_path = "etc/valved.yaml";
  std::string robot;
  double timeout_s = 5.0;
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--config") {
      if (!value(config_path)) return usage("--config needs a file");
    } else if (a.rfind("--config=", 0) == 0) {
      config_path = a.substr(9);
    } else if (a == "--robot") {
      if (!value(robot)) return usage("--robot needs an id");
    } else if (a.rfind("--robot=", 0) == 0) {
      robot = a.substr(8);
    } else if (a == "--timeout") {
      if (!value(v) || !parse_double(v, timeout_s) || timeout_s <= 0)
        return usage("--timeout needs seconds > 0");
    } else if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return kExitOk;
    } else {
      args.push_back(a);
    }
  }
  if (args.empty()) return usage("no command");
  const std::string cmd = args[0];
  const std::vector<std::string> rest(args.begin() + 1, args.end());

  valved::Config config;
  try {
    config = valved::load_config(config_path);
  } catch (const std::exception& e) {
    std::cerr << "valvectl: " << e.what() << "\n";
    return kExitUsage;
  }
  if (robot.empty()) robot = config.dds.robot_id;

  valved::Command c;
  c.id = valved::DdsClient::new_command_id();
  bool is_command = true;
  if (cmd == "status" || cmd == "watch" || cmd == "robots") {
    is_command = false;
  } else if (std::string why; !valved::parse_operator_command(args, config.procedure, c, why)) {
    return usage(why);
  }

  // Parse watch/status options before joining the domain: bad usage costs nothing.
  bool json = false;
  long count = -1;
  std::string until;
  double duration_s = -1;
  if (cmd == "status") {
    for (const auto& a : rest) {
      if (a == "--json")
        json = true;
      else
        return usage("status: unknown option '" + a + "'");
    }
  } else if (cmd == "watch") {
    for (std::size_t i = 0; i < rest.size(); ++i) {
      std::string v;
      if (rest[i] == "--count" && i + 1 < rest.size()) {
        double n = 0;
        if (!parse_double(rest[++i], n) || n < 1) return usage("--count needs a number >= 1");
        count = static_cast<long>(n);
      } else if (rest[i] == "--until" && i + 1 < rest.size()) {
        until = rest[++i];
      } else if (rest[i] == "--duration" && i + 1 < rest.size()) {
        if (!parse_double(rest[++i], duration_s) || duration_s <= 0)
          return usage("--duration needs seconds > 0");
      } else {
        return usage("watch: unknown option '" + rest[i] + "'");
      }
    }
  } else if (cmd == "robots" && !rest.empty()) {
    return usage("robots takes no arguments");
  }

  valved::DdsClient client(config.dds);
  if (is_command) return send(client, robot, c, timeout_s);

  if (cmd == "robots") {
    const auto all = client.robots(std::min(timeout_s, 1.5));
    if (all.empty()) {
      std::cerr << "valvectl: no valved on domain " << config.dds.domain_id << "\n";
      return kExitUsage;
    }
    for (const auto& r : all) {
      std::cout << r.robot_id << "  " << r.snapshot.state.view()
                << (r.snapshot.simulator ? "  simulator" : "") << "\n";
    }
    return kExitOk;
  }

  const auto st = client.status(robot, timeout_s);
  if (!st) {
    std::cerr << "valvectl: no status from robot '" << robot << "' within " << timeout_s << " s\n";
    return kExitUsage;
  }
  if (cmd == "status") {
    std::cout << (json ? valved::status_to_json(*st) + "\n" : valved::status_to_text(*st));
    return kExitOk;
  }

  // watch
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  std::cout << valved::status_to_text(*st) << std::flush;
  long shown = 0;
  struct timespec t0 {};
  clock_gettime(CLOCK_MONOTONIC, &t0);
  auto elapsed = [&] {
    struct timespec t {};
    clock_gettime(CLOCK_MONOTONIC, &t);
    return static_cast<double>(t.tv_sec - t0.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec - t0.tv_nsec);
  };
  while (!g_stop) {
    if (duration_s > 0 && elapsed() >= duration_s) break;
    const auto e = client.next_event(robot, 0.2);
    const auto latest = client.status(robot, 0.0);
    if (!e) {
      if (!latest) {
        std::cerr << "valvectl: robot '" << robot << "' left the domain\n";
        return kExitUsage;
      }
      continue;
    }
    std::cout << valved::event_to_line(*e, latest ? &*latest : nullptr) << "\n" << std::flush;
    ++shown;
    if (count > 0 && shown >= count) break;
    if (!until.empty() && e->event.kind == valved::EventKind::kTransition && e->event.to_state == until)
      break;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const valved::DdsError& e) {
    std::cerr << "valvectl: DDS: " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "valvectl: " << e.what() << "\n";
  }
  return kExitUsage;
}
