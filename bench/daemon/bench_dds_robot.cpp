// The robot over DDS: what the path adds against the in-process simulator.
//   dds.joint_state_age_p99_us   a control tick's reading, tick time - the joint state's stamp
//                                (DdsRobotBackend, a stand-in Baxter publishing at 100 Hz in a
//                                forked process on loopback)
//   dds.command_latency_p99_us   command() on the tick -> the JointCommand_ taken at the robot
//   dds.sim_joint_state_age_p99_us  baseline: the same tick's reading from valved::SimBackend
// Ticks are a 20 ms loop on absolute deadlines (SCHED_FIFO tried), like the control thread's.
//   bench_dds_robot [--json=FILE] [--mode=full|quick]
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <fcntl.h>
#include <unistd.h>

#include "baxter_core_msgs.h"
#include "bench_report.hpp"
#include "daemon/backends/dds/backend_dds_robot.hpp"
#include "daemon/backends/sim/backend_sim.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "daemon/dds/dds_messages.hpp"
#include "daemon/dds/dds_participant.hpp"
#include "daemon/dds/dds_topic.hpp"
#include "ros2.h"
#include "rt/rt_setup.hpp"

namespace {

constexpr const char* kLoopback = VALVED_SOURCE_DIR "/etc/cyclonedds-loopback.xml";

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
std::int64_t real_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

valved::Config bench_config() {
  valved::Config c = valved::load_config(VALVED_SOURCE_DIR "/etc/valved.yaml");
  c.backend.kind = "dds";
  c.dds.config = kLoopback;
  const std::string prefix = "rt/bench_" + std::to_string(::getpid()) + "/robot/";
  c.backend.topics.joint_states = prefix + "joint_states";
  c.backend.topics.left_command = prefix + "limb/left/joint_command";
  c.backend.topics.right_command = prefix + "limb/right/joint_command";
  c.backend.topics.head_command = prefix + "head/command_head_pan";
  c.backend.topics.head_state = prefix + "head/head_state";
  c.backend.topics.robot_state = prefix + "state";
  return c;
}

struct Receipt {
  std::int64_t marker = 0;
  std::int64_t at_ns = 0;  // CLOCK_MONOTONIC, the same clock as the parent's
};

// The robot: joint states at 100 Hz (CLOCK_REALTIME stamps), an enabled state, and every left
// command's marker (command[0] in micro-rad/s) with the time it was taken, into the pipe.
[[noreturn]] void stand_in_robot(const valved::Config& c, int out_fd, int stop_fd) {
  valved::DdsParticipant p(c.dds);
  valved::DdsTopic js_t(p, sensor_msgs_msg_dds__JointState__desc, c.backend.topics.joint_states.c_str(),
                        valved::DdsTopicKind::kRos);
  valved::DdsTopic st_t(p, baxter_core_msgs_msg_dds__AssemblyState__desc, c.backend.topics.robot_state.c_str(),
                        valved::DdsTopicKind::kRos);
  valved::DdsTopic cmd_t(p, baxter_core_msgs_msg_dds__JointCommand__desc, c.backend.topics.left_command.c_str(),
                         valved::DdsTopicKind::kRos);
  valved::DdsWriter<sensor_msgs_msg_dds__JointState_> js(js_t);
  valved::DdsWriter<baxter_core_msgs_msg_dds__AssemblyState_> st(st_t);
  valved::DdsReader<baxter_core_msgs_msg_dds__JointCommand_> cmd(cmd_t);
  const auto names = valved::baxter_joint_names();
  std::array<char*, valved::kRosJointCount> ptrs{};
  std::array<std::string, valved::kRosJointCount> owned = names;
  for (std::size_t i = 0; i < ptrs.size(); ++i) ptrs[i] = owned[i].data();
  std::array<double, valved::kRosJointCount> q{};
  sensor_msgs_msg_dds__JointState_ m{};
  char empty[1] = {'\0'};
  m.header.frame_id = empty;
  m.name = {valved::kRosJointCount, valved::kRosJointCount, ptrs.data(), false};
  m.position = {valved::kRosJointCount, valved::kRosJointCount, q.data(), false};
  {
    rt::RtPolicy policy;
    policy.priority = 60;
    policy.lock_memory = false;
    (void)rt::RtSetup(policy).apply_to_current_thread();
  }
  std::int64_t next = mono_ns();
  while (true) {
    char b;
    if (::read(stop_fd, &b, 1) == 0) break;  // the parent closed the pipe (non-blocking fd)
    (void)cmd.wait(0.001);
    const std::int64_t now = mono_ns();
    cmd.take([&](const baxter_core_msgs_msg_dds__JointCommand_& c, const dds_sample_info_t& info) {
      if (!info.valid_data || c.command._length == 0) return;
      const Receipt r{static_cast<std::int64_t>(std::llround(c.command._buffer[0] * 1e6)), now};
      if (r.marker > 0) (void)!::write(out_fd, &r, sizeof r);
    });
    if (now >= next) {
      const std::int64_t t = real_ns();
      m.header.stamp.sec = static_cast<std::int32_t>(t / 1'000'000'000);
      m.header.stamp.nanosec = static_cast<std::uint32_t>(t % 1'000'000'000);
      (void)js.write(m);
      baxter_core_msgs_msg_dds__AssemblyState_ s{true, false, false, 0, 0};
      (void)st.write(s);
      next += 10'000'000;
      if (next < now) next = now + 10'000'000;
    }
  }
  ::close(out_fd);
  std::_Exit(0);
}

/// n ticks of 20 ms on absolute deadlines; f(tick, tick time on CLOCK_MONOTONIC).
template <class F>
void tick_loop(int n, F&& f) {
  rt::RtPolicy policy;
  policy.priority = 80;
  policy.lock_memory = false;
  (void)rt::RtSetup(policy).apply_to_current_thread();
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (int i = 0; i < n; ++i) {
    next.tv_nsec += 20'000'000;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    f(i, mono_ns());
  }
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Options options = bench::parse_options(argc, argv);
  ::setenv("CYCLONEDDS_URI", (std::string("file://") + kLoopback).c_str(), 0);
  const int ticks = options.quick ? 500 : 3000;  // 10 s or 60 s
  const valved::Config config = bench_config();

  int receipts[2], stop[2];
  if (::pipe(receipts) != 0 || ::pipe(stop) != 0) return 1;
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(receipts[0]);
    ::close(stop[1]);
    (void)::fcntl(stop[0], F_SETFL, O_NONBLOCK);
    stand_in_robot(config, receipts[1], stop[0]);
  }
  ::close(receipts[1]);
  ::close(stop[0]);

  bench::Report report;
  int rc = 0;
  std::vector<double> age_us, latency_us;
  {
    const kinematics::RobotDescription robot = valved::load_robot(config);
    const valved::DaemonClock clock;
    valved::DdsRobotBackend backend(config, robot, clock);
    backend.start();
    valved::RobotSample s;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!(backend.read(s) && s.condition == valved::RobotCondition::kReady) &&
           std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (s.condition != valved::RobotCondition::kReady) {
      std::fprintf(stderr, "bench_dds_robot: the stand-in robot did not come up\n");
      rc = 1;
    }
    std::vector<std::int64_t> tick_ns(static_cast<std::size_t>(ticks) + 1, 0);
    age_us.reserve(static_cast<std::size_t>(ticks));
    std::thread control([&] {
      tick_loop(ticks, [&](int i, std::int64_t now) {
        valved::RobotSample r;
        if (backend.read(r) && r.valid) age_us.push_back(1e6 * (clock.at(now) - r.stamp_t));
        valved::RobotCommandSample c;
        c.qdot[0][0] = 1e-6 * (i + 1);  // the marker: far below anything that moves an arm
        tick_ns[static_cast<std::size_t>(i + 1)] = mono_ns();
        backend.command(c);
      });
    });
    control.join();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    backend.stop();
    ::close(stop[1]);  // the robot exits and closes its end
    Receipt r;
    std::vector<bool> seen(tick_ns.size(), false);
    while (::read(receipts[0], &r, sizeof r) == static_cast<ssize_t>(sizeof r)) {
      if (r.marker <= 0 || r.marker > ticks || seen[static_cast<std::size_t>(r.marker)]) continue;
      seen[static_cast<std::size_t>(r.marker)] = true;
      latency_us.push_back(1e-3 * static_cast<double>(r.at_ns - tick_ns[static_cast<std::size_t>(r.marker)]));
    }
    ::waitpid(child, nullptr, 0);
  }

  // Baseline: the in-process simulator's readings on the same tick.
  std::vector<double> sim_age_us;
  {
    valved::Config c = config;
    c.backend.kind = "sim";
    const kinematics::RobotDescription robot = valved::load_robot(c);
    const sim::Scene scene = valved::load_scene(VALVED_SOURCE_DIR "/etc/scenes/paper.yaml", robot);
    const valved::DaemonClock clock;
    valved::SimBackend sim(c, robot, scene, 1, clock);
    sim.start();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::thread control([&] {
      tick_loop(ticks, [&](int, std::int64_t now) {
        valved::RobotSample r;
        if (sim.read(r) && r.valid) sim_age_us.push_back(1e6 * (clock.at(now) - r.stamp_t));
      });
    });
    control.join();
    sim.stop();
  }

  auto put = [&](const std::string& name, const std::vector<double>& v) {
    report.set(name + "_p50_us", bench::percentile(v, 0.5));
    report.set(name + "_p99_us", bench::percentile(v, 0.99));
    report.set(name + "_max_us", bench::percentile(v, 1.0));
  };
  put("dds.joint_state_age", age_us);
  put("dds.command_latency", latency_us);
  put("dds.sim_joint_state_age", sim_age_us);
  report.set("dds.commands_received_ratio", static_cast<double>(latency_us.size()) / ticks);
  std::printf("bench_dds_robot: %d ticks of 20 ms; %zu commands taken at the robot\n", ticks, latency_us.size());
  if (latency_us.size() < static_cast<std::size_t>(ticks) * 9 / 10) rc = 1;
  return report.finish(options) ? rc : 1;
}
