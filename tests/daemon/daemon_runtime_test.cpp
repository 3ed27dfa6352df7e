// The daemon's real threads and queues against the simulator: no allocation on the control
// thread, stalled, dead and garbage cameras, a valve turned end to end. Every test that runs the
// simulator faster than real time (backend.time_scale) says why; the control core sees its
// nominal 20 ms period in daemon time either way.
#include "daemon/drivers/daemon_runtime.hpp"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "daemon/backends/sim/sim_mapping.hpp"
#include "daemon/dds/dds_client.hpp"
#include "daemon/drivers/daemon_valve_names.hpp"
#include "daemon_test_support.hpp"
#include "three_panel_scene.hpp"

namespace {

using testing_support::CameraFault;
using testing_support::SimDaemon;

valved::DaemonOptions quiet_options() {
  valved::DaemonOptions o;
  o.dds = false;
  o.print = false;
  return o;
}

struct AllocationProbe {
  static constexpr std::uint64_t kStartCycle = 100;  // start-up (first snapshot, first frames) is over
  std::atomic<std::uint64_t> start{0};
  std::atomic<std::uint64_t> allocations{0};
  std::atomic<std::uint64_t> cycles_counted{0};

  static void hook(void* self, std::uint64_t cycle) noexcept {
    auto* p = static_cast<AllocationProbe*>(self);
    const std::uint64_t now = testing_support::thread_allocations();
    if (cycle == kStartCycle) p->start.store(now);
    if (cycle > kStartCycle) {
      p->allocations.store(now - p->start.load());
      p->cycles_counted.store(cycle - kStartCycle);
    }
  }
};

TEST(DaemonControlThread, DoesNotAllocateOverThousandsOfCyclesWithDds) {
  // time_scale 4: 3000 real cycles (5 ms wall each) in 15 s; allocation does not depend on rate.
  valved::Config config = testing_support::daemon_config();
  config.backend.time_scale = 4.0;
  config.dds.robot_id = "daemon-alloc-test";
  AllocationProbe probe;
  valved::DaemonOptions o = quiet_options();
  o.dds = true;  // offer_status / push_event are on the path too
  o.hook = {&AllocationProbe::hook, &probe};
  SimDaemon d(config, config.backend.scene, o);
  d.daemon->start();
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(40);
  while (probe.cycles_counted.load() < 3000 && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const valved::StatusSnapshot s = d.daemon->latest_status();
  const valved::DaemonReport r = d.daemon->stop();
  EXPECT_GE(probe.cycles_counted.load(), 3000u);
  EXPECT_EQ(probe.allocations.load(), 0u)
      << "allocations on the control thread over " << probe.cycles_counted.load() << " cycles";
  // The cycles were real work: the schedule's first valve reached the core (a first job done in
  // time leaves the machine in Wait, watching that panel, with no target of its own).
  EXPECT_TRUE(s.has_target || s.state.view() == "wait") << s.state.c_str();
  EXPECT_NE(s.state.view(), "idle");
  // Status names the sub-phase after the state: "return/joint_way_back", or the state alone.
  EXPECT_EQ(s.state_phase.view().substr(0, s.state.view().size()), s.state.view()) << s.state_phase.c_str();
  EXPECT_GT(r.transitions, 0);
  EXPECT_EQ(r.last_command.max_abs(), 0.0);
}

TEST(DaemonDds, AScenesOwnPanelsAreTheOperatorsAndEveryRejectionReachesHimWithItsReason) {
  // The real daemon on a scene of three panels (1, 3 and 4 valves; the config says 2 of 4) and an
  // operator's DDS participant on loopback. The scene's operator schedules nothing.
  valved::Config config = testing_support::daemon_config();
  config.dds.robot_id = "daemon-three-panels";
  const std::filesystem::path scene = testing_support::write_three_panel_scene("daemon-three-panels", "");
  valved::DaemonOptions o = quiet_options();
  o.dds = true;
  SimDaemon d(config, scene.string(), o);
  std::filesystem::remove(scene);
  d.daemon->start();
  valved::DdsClient client(config.dds);
  ASSERT_TRUE(client.status(config.dds.robot_id, 20.0));
  auto target = [&](std::initializer_list<const char*> valves) {
    valved::Command c;
    c.id = valved::DdsClient::new_command_id();
    c.kind = valved::CommandKind::kTarget;
    for (const char* v : valves)
      c.targets[c.target_count++] = {valved::ValveString(v), kinematics::Direction::kClockwise, 1.0};
    return c;
  };
  // A valve 4 on the panel of three: the DDS rules reject it, the acknowledgement says why.
  const valved::CommandReply unknown = client.send(config.dds.robot_id, target({"P2/V4"}), 10.0);
  EXPECT_EQ(unknown.outcome, valved::CommandOutcome::kRejected);
  EXPECT_NE(unknown.reason.find("unknown valve P2/V4"), std::string::npos) << unknown.reason;

  // The third panel's fourth valve, beyond the config's panels: the control core takes it.
  const valved::Command third = target({"P3/V4"});
  const valved::CommandReply accepted = client.send(config.dds.robot_id, third, 10.0);
  ASSERT_EQ(accepted.outcome, valved::CommandOutcome::kAccepted) << accepted.reason;
  EXPECT_TRUE(d.wait_for([](const valved::StatusSnapshot& s) { return s.has_target; }, 20.0));
  const valved::StatusSnapshot s = d.daemon->latest_status();
  EXPECT_EQ(s.target.valve.view(), "right/d");

  // Past what the DDS rules judge, the control core's own rejection (its job queue of 32 full)
  // reaches the operator as an event carrying his command's id and the core's reason.
  valved::Command many = target({});
  while (many.target_count < valved::kMaxValveTargets)
    many.targets[many.target_count++] = {valved::ValveString("low/c"), kinematics::Direction::kClockwise,
                                         1.0};
  // Sixteen and sixteen fill it (the first job left it for the head search); the third sixteen
  // pass the DDS rules, which do not know the queue, and the core refuses them.
  for (int k = 0; k < 3; ++k) {
    many.id = valved::DdsClient::new_command_id();
    ASSERT_EQ(client.send(config.dds.robot_id, many, 10.0).outcome, valved::CommandOutcome::kAccepted);
  }
  const std::uint64_t refused_id = many.id;
  std::optional<valved::Event> refused;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!refused && std::chrono::steady_clock::now() < end) {
    const auto e = client.next_event(config.dds.robot_id, 1.0);
    if (!e) continue;
    if (e->event.kind != valved::EventKind::kCommandRejected) continue;
    // Only the full queue is refused: never the third panel's target.
    EXPECT_NE(e->event.command_id, third.id) << e->event.reason.c_str();
    if (e->event.command_id == refused_id) refused = e->event;
  }
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->reason.view(), "job queue full");
  (void)d.daemon->stop();
}

TEST(DaemonVision, StalledHandCameraStopsTheArmAndIsReported) {
  // time_scale 2: Head Search and Arm Search take ~20 s of daemon time; the stall is what matters.
  valved::Config config = testing_support::daemon_config();
  config.backend.time_scale = 2.0;
  std::atomic<int> left{0}, right{0};
  SimDaemon d(config, config.backend.scene, quiet_options(), {nullptr, &left, &right});
  d.daemon->start();
  const bool hand_in_use = d.wait_for(
      [](const valved::StatusSnapshot& s) {
        return s.state == "zoom_centralization" || s.state == "pose_estimation" ||
               s.state == "alignment_corrections";
      },
      90.0);
  ASSERT_TRUE(hand_in_use) << "never reached a hand-camera step; state "
                           << d.daemon->latest_status().state.c_str();
  const valved::StatusSnapshot in_step = d.daemon->latest_status();
  if (in_step.state == "zoom_centralization") {  // a state with phases shows the one it is in
    EXPECT_TRUE(in_step.state_phase == "zoom_centralization/via" ||
                in_step.state_phase == "zoom_centralization/in")
        << in_step.state_phase.c_str();
  }
  left.store(static_cast<int>(CameraFault::kStall));
  right.store(static_cast<int>(CameraFault::kStall));
  // The core must hold (stale data) and then fault (vision down), with the arm stopped.
  const bool reported = d.wait_for(
      [](const valved::StatusSnapshot& s) {
        return testing_support::has_fault(s, "vision_down") || testing_support::has_fault(s, "stale_hold");
      },
      10.0);
  EXPECT_TRUE(reported) << "state " << d.daemon->latest_status().state.c_str();
  const bool stopped = d.wait_for(
      [](const valved::StatusSnapshot& s) { return testing_support::max_command(s) < 1e-9; }, 10.0);
  EXPECT_TRUE(stopped) << "arm command " << testing_support::max_command(d.daemon->latest_status());
  const valved::DaemonReport r = d.daemon->stop();
  EXPECT_FALSE(r.vision_died[1] || r.vision_died[2]);
  EXPECT_EQ(r.last_command.max_abs(), 0.0);
}

TEST(DaemonVision, DeadVisionThreadIsReportedAndNothingCrashes) {
  valved::Config config = testing_support::daemon_config();
  std::atomic<int> head{static_cast<int>(CameraFault::kThrow)};
  SimDaemon d(config, config.backend.scene, quiet_options(), {&head, nullptr, nullptr});
  d.daemon->start();
  // The head camera's thread dies at its first grab (the schedule lights a valve at t = 0).
  EXPECT_TRUE(d.wait_for(
      [](const valved::StatusSnapshot& s) { return testing_support::has_fault(s, "vision_thread_died"); },
      10.0));
  std::this_thread::sleep_for(std::chrono::seconds(3));  // the daemon goes on without the camera
  const valved::StatusSnapshot s = d.daemon->latest_status();
  EXPECT_LT(testing_support::max_command(s), 1e-9) << "the arms never move without a valve seen";
  const valved::DaemonReport r = d.daemon->stop();
  EXPECT_TRUE(r.vision_died[0]);
  EXPECT_GT(r.control_cycles, 100u);
}

TEST(ValveNames, SceneNamesAndNumbersMapToOneBasedIds) {
  const valved::Config config = testing_support::daemon_config();
  const kinematics::RobotDescription robot = valved::load_robot(config);
  const sim::Scene scene = valved::load_scene(config.backend.scene, robot);
  const valved::ValveNames names = valved::valve_names(scene);
  ASSERT_TRUE(names.find("left/b").has_value());
  EXPECT_EQ(*names.find("left/b"), (fsm::ValveId{1, 2}));
  EXPECT_EQ(*names.find("2/3"), (fsm::ValveId{2, 3}));
  EXPECT_EQ(*names.find("P2/V4"), (fsm::ValveId{2, 4}));
  EXPECT_FALSE(names.find("3/1").has_value());
  EXPECT_FALSE(names.find("left/z").has_value());
  EXPECT_EQ(names.name({2, 1}), "right/a");
  EXPECT_EQ(names.flat_index({2, 1}), 4);
  EXPECT_EQ(names.flat_index({3, 1}), -1);
  const valved::ValveNames numbers(config.procedure);
  EXPECT_EQ(numbers.name({1, 2}), "1/2");
  EXPECT_FALSE(numbers.find("left/b").has_value());
  // The machine's layout is the names': the config's two panels of four here.
  const fsm::ValveLayout l = numbers.layout();
  EXPECT_EQ(l.panels(), config.procedure.panels);
  EXPECT_EQ(l.valves(2), config.procedure.valves_per_panel);
}

TEST(ValveNames, AScenesPanelsGiveTheMachineTheirOwnValveCounts) {
  const valved::Config config = testing_support::daemon_config();
  const kinematics::RobotDescription robot = valved::load_robot(config);
  const std::filesystem::path file = testing_support::write_three_panel_scene("names-three-panels", "");
  const sim::Scene scene = valved::load_scene(file.string(), robot);
  std::filesystem::remove(file);
  const valved::ValveNames names = valved::valve_names(scene);
  EXPECT_EQ(*names.find("right/d"), (fsm::ValveId{3, 4}));
  EXPECT_EQ(*names.find("P2/V3"), (fsm::ValveId{2, 3}));
  EXPECT_FALSE(names.find("P2/V4").has_value());
  const fsm::ValveLayout l = names.layout();
  ASSERT_EQ(l.panels(), 3);
  EXPECT_EQ(l.valves(1), 1);
  EXPECT_EQ(l.valves(2), 3);
  EXPECT_EQ(l.valves(3), 4);
  EXPECT_EQ(l.check({2, 4}), fsm::ValveCheck::kUnknownValve);
  EXPECT_EQ(l.check({3, 4}), fsm::ValveCheck::kKnown);
}

TEST(DaemonVision, GarbageAndMissingFramesAreHarmless) {
  // time_scale 2: more garbage frames per wall second.
  valved::Config config = testing_support::daemon_config();
  config.backend.time_scale = 2.0;
  std::atomic<int> head{static_cast<int>(CameraFault::kGarbage)};
  SimDaemon d(config, config.backend.scene, quiet_options(), {&head, nullptr, nullptr});
  d.daemon->start();
  std::this_thread::sleep_for(std::chrono::seconds(6));
  const valved::StatusSnapshot s = d.daemon->latest_status();
  const valved::DaemonReport r = d.daemon->stop();
  // Garbage never finds a valve: the head keeps searching, the arms never move, no thread dies.
  EXPECT_EQ(s.state.view(), "head_search");
  EXPECT_LT(testing_support::max_command(s), 1e-9);
  EXPECT_FALSE(r.vision_died[0]);
  EXPECT_GT(r.frames[0], 20u);
  EXPECT_GT(r.control_cycles, 400u);
}

std::string single_valve_scene(const std::string& valve) {
  std::ifstream in(VALVED_SOURCE_DIR "/etc/scenes/paper.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::size_t at = text.find("\nschedule:");
  text = text.substr(0, at) + "\nschedule:\n  - {at_s: 0, valve: " + valve +
         ", priority: 1, direction: cw, angle_deg: 90}\n";
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("valved-daemon-test-" + std::to_string(::getpid()) + ".yaml"))
                               .string();
  std::ofstream(path) << text;
  return path;
}

TEST(DaemonIntegration, TurnsOneEasyValveThroughTheRealThreads) {
  // One valve (right/a, tilted 15 deg up and 20 deg aside) rather than the whole schedule: the
  // procedure does not yet turn every valve of the scene (see valve-eval in the README), and this
  // test is about the threads and queues. Real time: at time_scale 2 the
  // hand camera's render + vision cannot keep 20 fps of daemon time on 2 shared cores, and the
  // core rightly reports vision_down.
  valved::Config config = testing_support::daemon_config();
  // The simulator's thread runs at normal priority beside the other tests: one stall of it over
  // 0.1 s is a robot_silent fault that holds the arm until an operator resumes. That fault has
  // tests of its own; this one is about the threads carrying a whole job.
  config.core.robot_state_timeout_s = 0.5;
  const std::string scene = single_valve_scene("right/a");
  valved::DaemonOptions o = quiet_options();
  o.demo = true;
  o.max_wall_s = 240.0;  // the run itself takes 60-120 s; a detour to the other arm adds up to 60 s
  SimDaemon d(config, scene, o);
  std::filesystem::remove(scene);
  d.daemon->start();
  while (!d.daemon->finished()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const valved::DaemonReport r = d.daemon->stop();
  std::string trace;
  for (const valved::Event& e : d.daemon->events()) {
    trace += std::string(valved::to_string(e.kind)) + " " + std::string(e.from_state.view()) + " -> " +
             std::string(e.to_state.view()) + " (" + std::string(e.reason.view()) + ")\n";
  }
  EXPECT_TRUE(r.finished_by_demo) << trace;
  EXPECT_EQ(r.progress.total, 1);
  EXPECT_EQ(r.progress.done, 1) << trace;
  EXPECT_EQ(r.jobs_succeeded, 1) << trace;
  EXPECT_EQ(r.jobs_failed, 0) << trace;
  EXPECT_EQ(r.progress.collisions, 0) << trace;
  EXPECT_TRUE(r.progress.arms_at_rest);  // the demo ends only once both arms are still
  // The head camera's results as the core took them: measured, and within the age it may use.
  EXPECT_GT(r.vision_latency[0].results, 0u);
  EXPECT_GT(r.vision_latency[0].p50_ms, 0.0);
  EXPECT_GE(r.vision_latency[0].p99_ms, r.vision_latency[0].p50_ms);
  EXPECT_LT(r.vision_latency[0].p50_ms, 1e3 * config.core.max_measurement_age_s);
  EXPECT_EQ(r.last_command.max_abs(), 0.0);
}

}  // namespace
