// The daemon and the lock-step runner drive one control core through one DriverShell: the same
// config must give the same camera pipelines, whichever driver builds them.
#include "daemon/drivers/driver_shell.hpp"

#include <gtest/gtest.h>

#include "daemon/backends/sim/sim_mapping.hpp"
#include "daemon/drivers/lockstep/lockstep_runner.hpp"
#include "daemon_test_support.hpp"
#include "three_panel_scene.hpp"

namespace {

using testing_support::SimDaemon;

struct BothDrivers {
  BothDrivers()
      : daemon(testing_support::daemon_config(), VALVED_SOURCE_DIR "/etc/scenes/paper.yaml", options()),
        runner(daemon.config, daemon.robot, daemon.scene, 1) {}
  static valved::DaemonOptions options() {
    valved::DaemonOptions o;
    o.dds = false;
    o.print = false;
    return o;
  }
  SimDaemon daemon;
  valved::LockstepRunner runner;
};

TEST(DriverShell, TheDaemonAndLockStepBuildEveryCameraPipelineAlike) {
  BothDrivers d;
  const valved::DriverShell& rt = d.daemon.daemon->shell();
  const valved::DriverShell& ls = d.runner.shell();
  for (int c = 0; c < fsm::kCameras; ++c) {
    SCOPED_TRACE(c);
    EXPECT_TRUE(rt.pipeline(c).params() == ls.pipeline(c).params());
    EXPECT_TRUE(rt.pipeline(c).camera() == ls.pipeline(c).camera());
  }
}

TEST(DriverShell, TheHeadCameraIdentifiesWithItsOwnToleranceAndNoRim) {
  const valved::Config config = testing_support::daemon_config();
  const kinematics::RobotDescription robot = valved::load_robot(config);
  const valved::DriverShell shell(config, robot);
  const vision::FrameProcessorParams& head = shell.pipeline(0).params();
  const vision::FrameProcessorParams& hand = shell.pipeline(1).params();
  EXPECT_DOUBLE_EQ(head.detector.square_tolerance, config.vision.head_square_tolerance);
  EXPECT_DOUBLE_EQ(hand.detector.square_tolerance, config.vision.square_tolerance);
  EXPECT_FALSE(head.rim_refine);
  EXPECT_EQ(hand.rim_refine, config.vision.wheel_plane == "rim");
  EXPECT_TRUE(shell.pipeline(1).params() == shell.pipeline(2).params());
}

TEST(DriverShell, OnlyTheHeadCameraIsNeededBeforeAJob) {
  const valved::Config config = testing_support::daemon_config();
  const kinematics::RobotDescription robot = valved::load_robot(config);
  valved::DriverShell shell(config, robot);
  EXPECT_EQ(shell.camera_mask(), 0u);  // idle: nothing to look for
  fsm::CoreInputs in;
  fsm::CoreOutputs out;
  in.robot.valid = true;
  in.robot.q = {kinematics::JointVector::Zero(), kinematics::JointVector::Zero()};
  in.command = valved::target_command({1, 2}, kinematics::Direction::kClockwise, 1.0);
  in.command.id = 1;
  shell.core().tick(in, out);
  EXPECT_EQ(shell.core().machine().state(), fsm::State::kHeadSearch);
  EXPECT_EQ(shell.camera_mask(), 1u);
}

TEST(DriverShell, TheMachineTakesJobsOnTheScenesPanelsNotTheConfigs) {
  const valved::Config config = testing_support::daemon_config();
  const kinematics::RobotDescription robot = valved::load_robot(config);
  const std::filesystem::path file = testing_support::write_three_panel_scene("shell-three-panels", "");
  const sim::Scene scene = valved::load_scene(file.string(), robot);
  std::filesystem::remove(file);
  // The scene's own layout (panels of 1, 3, 4 valves), and the config's (2 of 4) for comparison.
  valved::DriverShell with_scene(config, robot, valved::valve_names(scene).layout());
  valved::DriverShell with_config(config, robot);
  auto ack = [&](valved::DriverShell& shell, fsm::ValveId valve) {
    fsm::CoreInputs in;
    fsm::CoreOutputs out;
    in.robot.valid = true;
    in.robot.q = {kinematics::JointVector::Zero(), kinematics::JointVector::Zero()};
    in.command = valved::target_command(valve, kinematics::Direction::kClockwise, 1.0);
    in.command.id = 1;
    shell.core().tick(in, out);
    return out.machine.ack;
  };
  EXPECT_TRUE(ack(with_scene, {3, 4}).accepted);
  EXPECT_EQ(with_scene.core().machine().state(), fsm::State::kHeadSearch);
  const fsm::CommandAck on_config = ack(with_config, {3, 4});
  EXPECT_FALSE(on_config.accepted);
  EXPECT_STREQ(on_config.why, "unknown panel");
  valved::DriverShell fresh(config, robot, valved::valve_names(scene).layout());
  const fsm::CommandAck valve_four = ack(fresh, {2, 4});  // the panel of three has no fourth valve
  EXPECT_FALSE(valve_four.accepted);
  EXPECT_STREQ(valve_four.why, "unknown valve");
}

TEST(DriverShell, OperatorCommandsBecomeCoreCommandsByName) {
  const valved::Config config = testing_support::daemon_config();
  const kinematics::RobotDescription robot = valved::load_robot(config);
  const sim::Scene scene = valved::load_scene(VALVED_SOURCE_DIR "/etc/scenes/paper.yaml", robot);
  const valved::ValveNames names = valved::valve_names(scene);
  valved::Command c;
  c.kind = valved::CommandKind::kTarget;
  c.target_count = 2;
  c.targets[0].valve.assign("right/c");
  c.targets[0].direction = kinematics::Direction::kCounterClockwise;
  c.targets[0].angle_rad = 0.5;
  c.targets[1].valve.assign("9/9");  // unknown: dropped
  fsm::Command out;
  ASSERT_TRUE(valved::to_core_command(c, names, out));
  EXPECT_EQ(out.kind, fsm::CommandKind::kTarget);
  ASSERT_EQ(out.job_count, 1);
  EXPECT_EQ(out.jobs[0].valve.panel, 2);
  EXPECT_EQ(out.jobs[0].valve.valve, 3);
  EXPECT_EQ(out.jobs[0].direction, kinematics::Direction::kCounterClockwise);
  EXPECT_DOUBLE_EQ(out.jobs[0].angle_rad, 0.5);
  c.kind = valved::CommandKind::kLight;
  c.valve.assign("left/a");
  EXPECT_FALSE(valved::to_core_command(c, names, out));  // for the backend, not the core

  // The simulator's operator lighting a valve is the same target, by its flat index.
  sim::OperatorEvent lit;
  lit.what.valve = sim::valve_index(scene, "right/c");
  lit.what.direction = kinematics::Direction::kCounterClockwise;
  lit.what.angle = 0.5;
  const fsm::Command from_sim = valved::lit_command(scene, lit);
  EXPECT_EQ(from_sim.jobs[0].valve.panel, 2);
  EXPECT_EQ(from_sim.jobs[0].valve.valve, 3);
  EXPECT_EQ(from_sim.jobs[0].direction, kinematics::Direction::kCounterClockwise);
}

}  // namespace
