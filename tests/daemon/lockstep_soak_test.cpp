// The lock-step soak in little: the paper's schedule repeated to a few dozen valves in one
// LockstepRunner run; heap, C++ allocations and descriptors after the warm-up valve and after the
// last must agree (make soak-lockstep runs the same for 1,000 valves).
#include "daemon/drivers/lockstep/lockstep_soak.hpp"

#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "daemon/config/config.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"

namespace {

int soak_valves() {
  const char* s = std::getenv("VALVED_SOAK_TEST_VALVES");
  return s != nullptr ? std::atoi(s) : 12;
}

}  // namespace

TEST(LockstepSoak, RepeatsTheScheduleToTheAskedLengthInOrder) {
  const std::string root = VALVED_SOURCE_DIR;
  const valved::Config config = valved::load_config(root + "/etc/valved.yaml");
  const kinematics::RobotDescription robot = valved::load_robot(config);
  const sim::Scene base = valved::load_scene(root + "/etc/scenes/paper.yaml", robot);
  const sim::Scene s = valved::soak_scene(base, 10);
  ASSERT_EQ(s.schedule.size(), 10u);
  for (std::size_t i = 0; i < s.schedule.size(); ++i) {
    const sim::OperatorCommand& from = base.schedule[i % base.schedule.size()];
    EXPECT_EQ(s.schedule[i].valve, from.valve) << i;
    EXPECT_EQ(s.schedule[i].direction, from.direction) << i;
    EXPECT_DOUBLE_EQ(s.schedule[i].angle, from.angle) << i;
    EXPECT_EQ(s.schedule[i].at_s, 0.0) << i;
    EXPECT_EQ(s.schedule[i].priority, static_cast<int>(i));
  }
  sim::Scene empty = base;
  empty.schedule.clear();
  EXPECT_THROW((void)valved::soak_scene(empty, 4), std::invalid_argument);
}

TEST(LockstepSoak, HeapAndDescriptorsStayFlatOverALongSchedule) {
  const std::string root = VALVED_SOURCE_DIR;
  const valved::Config config = valved::load_config(root + "/etc/valved.yaml");
  const kinematics::RobotDescription robot = valved::load_robot(config);
  const sim::Scene base = valved::load_scene(root + "/etc/scenes/paper.yaml", robot);
  valved::SoakOptions options;
  options.valves = soak_valves();
  options.warmup_valve = 4;  // one round of the paper's schedule: every valve and arm has been used
  options.seed = 1;
  std::vector<std::int64_t> live;  // C++ allocations not yet freed, after every judged valve
  live.reserve(static_cast<std::size_t>(options.valves) + 1);
  options.on_sample = [&](const valved::SoakSample&) { live.push_back(testing_support::live_allocations()); };
  const valved::SoakReport r = valved::run_lockstep_soak(config, robot, base, options);

  ASSERT_EQ(r.samples.size(), static_cast<std::size_t>(options.valves)) << "seed " << options.seed;
  EXPECT_EQ(r.succeeded, options.valves);
  EXPECT_EQ(r.failed, 0);
  EXPECT_EQ(r.collisions, 0);
  for (const valved::SoakSample& s : r.samples) EXPECT_TRUE(s.success) << "valve " << s.valve;
  // Descriptors: none opened per job.
  EXPECT_EQ(r.fd_peak_growth, 0);
  EXPECT_EQ(r.last.open_fds, r.baseline.open_fds);
  // Heap bytes (malloc and new, every arena): within the bound after the warm-up.
  EXPECT_LE(r.heap_growth_bytes, static_cast<long long>(options.heap_growth_bound))
      << "baseline " << r.baseline.heap_bytes << " B, last " << r.last.heap_bytes << " B";
  // Live C++ allocations: the same count, to the few a job's queues hold at the moment of its
  // judgement (a deque's blocks), and no trend: a leak of one object per job would show 8 here.
  ASSERT_EQ(live.size(), r.samples.size());
  const std::int64_t at_warmup = live[static_cast<std::size_t>(options.warmup_valve) - 1];
  EXPECT_LE(live.back() - at_warmup, 4) << "live allocations " << at_warmup << " -> " << live.back();
  EXPECT_TRUE(r.heap_flat);
  EXPECT_TRUE(r.fds_flat);
  EXPECT_TRUE(r.passed);
}
