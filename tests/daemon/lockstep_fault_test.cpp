// The fault matrix's camera faults, in lock-step on the paper's scene: frames lost, late, frozen,
// noise or the wrong size on their way to vision. Each job ends as a success or a named failure
// in bounded time, with no contact, and the frames were really spoiled.
#include <string>

#include <gtest/gtest.h>

#include "daemon/config/config.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "daemon/drivers/lockstep/camera_faults.hpp"
#include "daemon/drivers/lockstep/lockstep_runner.hpp"
#include "paper_setup.hpp"
#include "sim/randomize_scene.hpp"

namespace {

using valved_test::Paper;

valved::TrialResult run_with(const Paper& paper, const valved::CameraFaults& faults, std::uint64_t seed) {
  sim::Scene trial = sim::randomize_scene(paper.scene, seed);
  sim::OperatorCommand c;
  c.valve = sim::valve_index(trial, "left/b");
  c.direction = kinematics::Direction::kClockwise;
  c.timeout_s = 200.0;
  trial.schedule = {c};
  valved::LockstepRunner runner(paper.config, paper.robot, trial, seed);
  valved::RunOptions options;
  options.max_sim_time_s = 200.0;
  options.camera_faults = faults;
  return runner.run(options);
}

}  // namespace

TEST(CameraFaults, EveryNamedFaultIsKnownAndSpoilsSomething) {
  const auto names = valved::camera_fault_names();
  ASSERT_EQ(names.size(), 6u);
  for (const std::string& n : names) {
    const auto f = valved::camera_fault_named(n);
    ASSERT_TRUE(f.has_value()) << n;
    EXPECT_TRUE(f->any()) << n;
  }
  EXPECT_FALSE(valved::camera_fault_named("camera_on_fire").has_value());
  valved::CameraFaults burst;
  burst.drop_burst_s = 2.0;  // every 20 s: [8, 10), [28, 30), ...
  EXPECT_FALSE(burst.in_burst(7.9, 2.0));
  EXPECT_TRUE(burst.in_burst(8.1, 2.0));
  EXPECT_TRUE(burst.in_burst(29.9, 2.0));
  EXPECT_FALSE(burst.in_burst(30.1, 2.0));
}

TEST(CameraFaults, LostLateAndSpoiledFramesEndEachJobNamedWithNoContactAndTheFramesWereSpoiled) {
  const Paper paper;
  for (const char* name : {"camera_drop_10pct", "camera_drop_burst_2s", "camera_delay_200ms",
                           "camera_frozen_2s", "camera_garbage_10pct", "camera_wrong_size_10pct"}) {
    const valved::TrialResult r = run_with(paper, *valved::camera_fault_named(name), 7);
    ASSERT_EQ(r.commands.size(), 1u) << name;
    const valved::CommandOutcome& o = r.commands[0];
    // Judged (a success or the machine's named reason), never left running.
    EXPECT_LT(o.finished_s, 200.0) << name;
    EXPECT_TRUE(o.success || !o.reason.empty()) << name;
    EXPECT_EQ(r.collisions, 0) << name << ": " << o.first_collision;
    EXPECT_EQ(r.unsafe.speed, 0) << name;
    EXPECT_EQ(r.unsafe.accel, 0) << name;
    EXPECT_EQ(r.unsafe.position, 0) << name;
    if (std::string(name) != "camera_delay_200ms") {
      EXPECT_GT(r.frames_faulted, 0u) << name;
    }
    // These the procedure rides through on the paper's scene.
    EXPECT_TRUE(o.success) << name << ": " << o.reason;
  }
}
