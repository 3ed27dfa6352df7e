// --loop-schedule's path: the simulator backend replays the scene's schedule once it is over,
// and the replayed "valve lit" events reach the control side as new operator commands.
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "daemon/backends/daemon_clock.hpp"
#include "daemon/backends/sim/backend_sim.hpp"
#include "daemon/config/config.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"

namespace {

struct LoopScene {
  std::string root = VALVED_SOURCE_DIR;
  valved::Config config = valved::load_config(root + "/etc/valved.yaml");
  kinematics::RobotDescription robot = valved::load_robot(config);
  sim::Scene scene = valved::load_scene(root + "/etc/scenes/paper.yaml", robot);
  LoopScene() {
    // One command nobody serves (no control thread runs): it times out after 0.5 s each round.
    scene.schedule.resize(1);
    scene.schedule[0].at_s = 0.0;
    scene.schedule[0].timeout_s = 0.5;
  }
};

/// Operator commands the backend hands over until `want` arrived or the world reached
/// `until_sim_s` (simulated time: the wall time this takes does not matter).
std::vector<fsm::Command> take_commands(valved::SimBackend& sim, std::size_t want, double until_sim_s) {
  std::vector<fsm::Command> got;
  while (got.size() < want && sim.with_world([](const sim::World& w) { return w.time(); }) < until_sim_s) {
    fsm::Command c;
    while (sim.poll_operator(c)) got.push_back(c);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  fsm::Command c;
  while (sim.poll_operator(c)) got.push_back(c);
  return got;
}

}  // namespace

TEST(SimBackendLoop, ReplaysTheScheduleAsNewOperatorCommands) {
  const LoopScene s;
  const valved::DaemonClock clock(10.0);
  valved::SimBackend sim(s.config, s.robot, s.scene, 1, clock);
  sim.loop_schedule(true);
  sim.start();
  const std::vector<fsm::Command> got = take_commands(sim, 3, 30.0);
  const valved::ScheduleProgress p = sim.schedule_progress();
  sim.stop();
  ASSERT_GE(got.size(), 3u);
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].kind, got[0].kind) << k;
    ASSERT_EQ(got[k].job_count, 1) << k;
    EXPECT_EQ(got[k].jobs[0].valve.panel, got[0].jobs[0].valve.panel) << k;
    EXPECT_EQ(got[k].jobs[0].valve.valve, got[0].jobs[0].valve.valve) << k;
    if (k > 0) {
      EXPECT_GT(got[k].id, got[k - 1].id) << "each round's command is a new one";
    }
  }
  EXPECT_GE(p.rounds, 2);
  // The counts sum every round: each finished round added its timed-out command.
  EXPECT_EQ(p.total, p.rounds + 1);
  EXPECT_GE(p.timed_out, p.rounds);
  EXPECT_EQ(p.done, 0);
}

TEST(SimBackendLoop, WithoutLoopingTheScheduleRunsOnce) {
  const LoopScene s;
  const valved::DaemonClock clock(10.0);
  valved::SimBackend sim(s.config, s.robot, s.scene, 1, clock);
  sim.start();
  // Six timeouts' worth of simulated time: a replay would have lit the valve again by then.
  const std::vector<fsm::Command> got = take_commands(sim, 2, 3.0);
  const valved::ScheduleProgress p = sim.schedule_progress();
  sim.stop();
  EXPECT_EQ(got.size(), 1u);
  EXPECT_EQ(p.rounds, 0);
  EXPECT_EQ(p.total, 1);
  EXPECT_EQ(p.timed_out, 1);
}
