// A full lock-step trial: the simulator, the vision pipeline and the control core run the six
// steps on the paper's scene until the scheduled valve is turned and the arm is back.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "daemon/config/config.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "daemon/drivers/lockstep/lockstep_runner.hpp"
#include "fsm/state.hpp"
#include "paper_setup.hpp"
#include "sim/randomize_scene.hpp"
#include "three_panel_scene.hpp"

namespace {

std::uint64_t trial_seed() {
  const char* s = std::getenv("VALVED_TRIAL_SEED");
  return s != nullptr ? std::strtoull(s, nullptr, 10) : 4;
}

using valved_test::Paper;

/// Seed's placement with one job, a quarter turn of `valve`, as valve-eval's trials run it.
sim::Scene one_job(const Paper& paper, std::uint64_t seed, const char* valve,
                   kinematics::Direction direction) {
  sim::Scene trial = sim::randomize_scene(paper.scene, seed);
  sim::OperatorCommand c;
  c.valve = sim::valve_index(trial, valve);
  c.direction = direction;
  trial.schedule = {c};
  return trial;
}

/// The paper's scene file with its left and right panels' `position:` replaced, loaded as valved
/// loads a scene (the file written for it is removed).
Paper with_panels_at(const Paper& paper, const std::string& left, const std::string& right,
                     const std::string& tag) {
  std::ifstream in(paper.root + "/etc/scenes/paper.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"[0.737, 0.516, 0.15]", left},
                                 {"[0.737, -0.516, 0.15]", right}}) {
    const std::size_t at = yaml.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) yaml.replace(at, from.size(), to);
  }
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / (tag + "-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(file) << yaml;
  Paper moved = paper;
  moved.scene = valved::load_scene(file.string(), paper.robot);
  std::filesystem::remove(file);
  return moved;
}

}  // namespace

TEST(LockstepTrial, TurnsTheScheduledValveAndReturns) {
  const Paper paper;
  const valved::Config& config = paper.config;
  const kinematics::RobotDescription& robot = paper.robot;
  const sim::Scene& scene = paper.scene;
  const std::uint64_t seed = trial_seed();
  sim::Scene trial = sim::randomize_scene(scene, seed);
  // One job keeps this under a minute: the scheduled valve's turn, on the right panel's upper-left
  // valve (tilted 15 deg up and 20 deg aside), a valve the procedure turns today.
  ASSERT_FALSE(trial.schedule.empty());
  trial.schedule.resize(1);
  const char* valve = std::getenv("VALVED_TRIAL_VALVE");
  trial.schedule[0].valve = sim::valve_index(trial, valve != nullptr ? valve : "right/a");
  ASSERT_GE(trial.schedule[0].valve, 0);
  trial.schedule[0].direction = kinematics::Direction::kClockwise;
  trial.schedule[0].angle = M_PI / 2.0;

  std::vector<std::string> steps;
  valved::RunOptions options;
  options.max_sim_time_s = 240.0;
  options.on_transition = [&](double, const fsm::Transition& t, const fsm::ControlCore&) {
    steps.push_back(fsm::to_string(t.to));
  };
  valved::LockstepRunner runner(config, robot, trial, seed);
  const valved::TrialResult r = runner.run(options);
  ASSERT_EQ(r.commands.size(), 1u);
  const valved::CommandOutcome& o = r.commands[0];
  EXPECT_TRUE(o.success) << "seed " << seed << ": " << o.reason;
  EXPECT_TRUE(r.all_succeeded);
  // Every one of the paper's six steps was passed through, in order.
  const std::vector<std::string> six = {"head_search",
                                        "arm_search",
                                        "zoom_centralization",
                                        "pose_estimation",
                                        "alignment_corrections",
                                        "approach",
                                        "turn",
                                        "retract",
                                        "return"};
  std::size_t k = 0;
  for (const auto& s : steps) {
    if (k < six.size() && s == six[k]) ++k;
  }
  EXPECT_EQ(k, six.size()) << "seed " << seed;
  EXPECT_TRUE(o.estimated);
  EXPECT_LT(o.position_error_mm, 10.0);
  EXPECT_NEAR(std::abs(o.turned_deg), o.angle_deg, 10.0);
  EXPECT_EQ(o.collisions, 0);
  // Where the fingers went in (truth): the fingers clear hub and spokes by about 7 mm when centred.
  EXPECT_TRUE(o.entered);
  EXPECT_LT(o.entry_offset_mm, 5.0);
  EXPECT_LT(o.entry_tilt_deg, 3.0);
  EXPECT_GT(r.sim_time_s / r.wall_time_s, 1.0);  // lock-step: faster than real time even on a busy machine
}

TEST(LockstepTrial, TheOperatorsScheduleTurnsEveryValveWhereTheArmsSwapSides) {
  // The demo's schedule on the placements of seeds 1 and 3: left/d's standoff is out of the left
  // arm's reach there, so the right arm takes it from right/c's looking posture, and right/a then
  // goes to the left arm. Both swapped arms used to stall on the way to the other panel; each now
  // waits until the arm it replaces is parked.
  const Paper paper;
  const valved::Config& config = paper.config;
  const kinematics::RobotDescription& robot = paper.robot;
  const sim::Scene& scene = paper.scene;
  for (const std::uint64_t seed : {1u, 3u}) {
    const sim::Scene trial = sim::randomize_scene(scene, seed);
    ASSERT_EQ(trial.schedule.size(), 4u);
    valved::RunOptions options;
    options.max_sim_time_s = 300.0;  // the demo's allowance
    std::vector<std::string> arms_swapped;
    options.on_transition = [&](double, const fsm::Transition& t, const fsm::ControlCore&) {
      // A swap parks the arm that could not, then sends the other across.
      if (t.to == fsm::State::kPark && fsm::swaps_arm(t.reason)) arms_swapped.push_back("x");
    };
    valved::LockstepRunner runner(config, robot, trial, seed);
    const valved::TrialResult r = runner.run(options);
    ASSERT_EQ(r.commands.size(), 4u);
    for (const valved::CommandOutcome& o : r.commands) {
      EXPECT_TRUE(o.success) << "seed " << seed << " " << o.valve << ": " << o.reason;
    }
    EXPECT_GE(arms_swapped.size(), 2u) << "seed " << seed << ": the placements no longer swap arms";
  }
}

TEST(LockstepTrial, AJobIsJudgedWhereItsReturnEndedWhenTheNextStartsAtOnce) {
  // Left/b, then left/d, both due at once: the operator lights left/d as soon as left/b is turned,
  // so when left/b's arm is back the next lit valve is on the panel its camera watches and the
  // next job starts a tick later (sec. 4). The judgement, a second later, used to find the arm
  // already on its way to the next valve: "not returned".
  const Paper paper;
  const valved::Config& config = paper.config;
  const kinematics::RobotDescription& robot = paper.robot;
  sim::Scene trial = sim::randomize_scene(paper.scene, 21);
  ASSERT_GE(trial.schedule.size(), 3u);
  trial.schedule = {trial.schedule[0], trial.schedule[2]};  // left/b, left/d
  ASSERT_EQ(trial.schedule[0].valve, sim::valve_index(trial, "left/b"));
  ASSERT_EQ(trial.schedule[1].valve, sim::valve_index(trial, "left/d"));
  trial.schedule[1].at_s = 0.0;
  trial.schedule[1].priority = trial.schedule[0].priority + 1;
  valved::RunOptions options;
  options.max_sim_time_s = 300.0;
  double returned_at = -1.0;
  bool started_at_once = false;
  options.on_transition = [&](double t, const fsm::Transition& tr, const fsm::ControlCore&) {
    if (tr.to == fsm::State::kWait && tr.reason == fsm::Reason::kReturned) returned_at = t;
    if (tr.reason == fsm::Reason::kValveOnSamePanel && returned_at >= 0.0 && t - returned_at < 1.0)
      started_at_once = true;
  };
  valved::LockstepRunner runner(config, robot, trial, 21);
  const valved::TrialResult r = runner.run(options);
  EXPECT_TRUE(started_at_once) << "the schedule no longer starts a job at once";
  ASSERT_EQ(r.commands.size(), 2u);
  for (const valved::CommandOutcome& o : r.commands) EXPECT_TRUE(o.success) << o.valve << ": " << o.reason;
}

TEST(LockstepTrial, TheRightArmTurnsTheLeftPanelsOuterUpperValveAndGetsBackPastTheParkedArm) {
  // Left/a, which only the right arm reaches: its wrist then works under the parked left arm's
  // shoulder. Backing out along the wheel's axis brought it nearer still, and on seed 9 the guard
  // stopped the return there ("not returned"); on seed 73 step 5's planned move ended behind the
  // standoff, nearer that shoulder, and every grip failed (no_arm_can_reach).
  const Paper paper;
  for (const std::uint64_t seed : {9u, 73u}) {
    const sim::Scene trial = one_job(paper, seed, "left/a", kinematics::Direction::kCounterClockwise);
    ASSERT_GE(trial.schedule[0].valve, 0);
    valved::RunOptions options;
    options.max_sim_time_s = 240.0;
    bool parked = false;
    options.on_transition = [&](double, const fsm::Transition& t, const fsm::ControlCore&) {
      parked = parked || t.to == fsm::State::kPark;
    };
    valved::LockstepRunner runner(paper.config, paper.robot, trial, seed);
    const valved::TrialResult r = runner.run(options);
    ASSERT_EQ(r.commands.size(), 1u);
    const valved::CommandOutcome& o = r.commands[0];
    EXPECT_TRUE(o.success) << "seed " << seed << ": " << o.reason;
    EXPECT_EQ(o.arm, "right") << "seed " << seed;
    EXPECT_TRUE(parked) << "seed " << seed;
    EXPECT_EQ(o.collisions, 0) << "seed " << seed;
    EXPECT_GT(r.arm_clearance_m, 2.0 * 0.05) << "seed " << seed;  // never touching (robot.arm_radius)
  }
}

TEST(LockstepTrial, AWheelThatFellShortInABlindTurnIsMadeUpFromTheStandoff) {
  // The fingers mostly hide the LEDs while they turn, so a turn that takes up more free play
  // between the spokes than turn_play_deg allows for ends short unseen. Here less play is allowed
  // for than this wheel has (it turns 15-20 deg free), and the LEDs may not turn it on: the turn
  // ends short, and back at the standoff the camera sees it and the arm goes in again (step 6c).
  Paper paper;
  paper.config.procedure.turn_play_rad = 8.0 * M_PI / 180.0;
  paper.config.procedure.max_turn_extra_rad = 0.0;
  const sim::Scene trial = one_job(paper, 134, "right/b", kinematics::Direction::kClockwise);
  ASSERT_GE(trial.schedule[0].valve, 0);
  valved::RunOptions options;
  options.max_sim_time_s = 240.0;
  int made_up = 0;
  options.on_transition = [&](double, const fsm::Transition& t, const fsm::ControlCore&) {
    if (t.reason == fsm::Reason::kTurnShort) ++made_up;
  };
  valved::LockstepRunner runner(paper.config, paper.robot, trial, 134);
  const valved::TrialResult r = runner.run(options);
  ASSERT_EQ(r.commands.size(), 1u);
  const valved::CommandOutcome& o = r.commands[0];
  EXPECT_GE(made_up, 1) << "the turn did not end short";
  EXPECT_TRUE(o.success) << o.reason;
  EXPECT_NEAR(std::abs(o.turned_deg), 90.0, 5.0);
  EXPECT_EQ(o.collisions, 0);
}

TEST(LockstepTrial, TheWayBackFromASteepLowerValveRetracesTheWayInAndTouchesNoNeighbour) {
  // A lower valve facing up is zoomed on from below its upper neighbour, and step 3 comes in
  // along its view axis to pass it. The way back must go out the same way: a straight joint path
  // to the zoom posture (seed 96's right/d) or a straight servo from it to the looking pose
  // (seed 60's left/d) brushed the upper wheel's rim after the turn.
  const Paper paper;
  for (const auto& [seed, valve] : {std::pair<std::uint64_t, const char*>{60, "left/d"}, {96, "right/d"}}) {
    const sim::Scene trial = one_job(paper, seed, valve, kinematics::Direction::kCounterClockwise);
    valved::RunOptions options;
    options.max_sim_time_s = 240.0;
    valved::LockstepRunner runner(paper.config, paper.robot, trial, seed);
    const valved::TrialResult r = runner.run(options);
    ASSERT_EQ(r.commands.size(), 1u);
    EXPECT_EQ(r.collisions, 0) << "seed " << seed << ": " << r.commands[0].first_collision;
    EXPECT_TRUE(r.all_succeeded) << "seed " << seed << ": " << r.commands[0].reason;
  }
}

TEST(LockstepTrial, AThirdPanelOfTheScenesOwnIsTurnedWithNoConfigChange) {
  // Three panels of 1, 3 and 4 valves at different azimuths and heights, written as a scene file
  // and loaded as valved loads one; the shipped config (procedure.panels 2) is not touched. The
  // job is on the third panel, the paper's right panel.
  const Paper paper;
  ASSERT_EQ(paper.config.procedure.panels, 2);
  const std::filesystem::path file = testing_support::write_three_panel_scene(
      "lockstep-three-panels", "  - {at_s: 0, valve: right/a, priority: 1, direction: cw, angle_deg: 90}\n");
  const sim::Scene scene = valved::load_scene(file.string(), paper.robot);
  std::filesystem::remove(file);
  ASSERT_EQ(scene.panels.size(), 3u);
  ASSERT_EQ(scene.panels[1].valves.size(), 3u);
  ASSERT_EQ(scene.schedule.size(), 1u);

  std::vector<fsm::Reason> reasons;
  valved::RunOptions options;
  options.max_sim_time_s = 240.0;
  options.on_transition = [&](double, const fsm::Transition& t, const fsm::ControlCore&) {
    reasons.push_back(t.reason);
  };
  valved::LockstepRunner runner(paper.config, paper.robot, scene, 1);
  const valved::TrialResult r = runner.run(options);
  ASSERT_EQ(r.commands.size(), 1u);
  const valved::CommandOutcome& o = r.commands[0];
  EXPECT_EQ(o.valve, "right/a");
  EXPECT_TRUE(o.success) << o.reason;
  EXPECT_NEAR(std::abs(o.turned_deg), 90.0, 10.0);
  EXPECT_EQ(o.collisions, 0);
  // The machine took the job (panel 3) and ran it to its end.
  ASSERT_FALSE(reasons.empty());
  EXPECT_EQ(reasons.front(), fsm::Reason::kNewJob);
  EXPECT_NE(std::find(reasons.begin(), reasons.end(), fsm::Reason::kInserted), reasons.end());
}

TEST(LockstepTrial, PanelsNearerThanThePapersAreTurnedWithTheFingersKeptOffTheirWheels) {
  // The paper's panels 0.72 m out instead of 0.9: the paper's looking pose (0.65 m out) would
  // stand the fingers among the wheels, which stand 0.08 m off the faces. Step 2 looks from the
  // head's fix on the wheel instead, and nothing is touched.
  const Paper paper;
  const Paper near = with_panels_at(paper, "[0.590, 0.413, 0.15]", "[0.590, -0.413, 0.15]", "near");
  // The upper rows: the head sees those of panels this near (their lower rows lie below its image).
  for (const auto& [seed, valve] : {std::pair<std::uint64_t, const char*>{2, "left/b"}, {5, "right/a"}}) {
    SCOPED_TRACE(valve);
    const sim::Scene trial = one_job(near, seed, valve, kinematics::Direction::kClockwise);
    valved::RunOptions options;
    options.max_sim_time_s = 240.0;
    valved::LockstepRunner runner(paper.config, paper.robot, trial, seed);
    const valved::TrialResult r = runner.run(options);
    ASSERT_EQ(r.commands.size(), 1u);
    EXPECT_TRUE(r.commands[0].success) << r.commands[0].reason;
    EXPECT_EQ(r.collisions, 0) << r.commands[0].first_collision;
  }
}

TEST(LockstepTrial, PanelsAboveAndBelowThePapersHeightAreTurnedWhereSeenAndAnUnseenValveIsNotFound) {
  // The paper's panels, 0.85 m out, the left one's centre raised to 0.35 m and the right one's
  // lowered to -0.05 m. The head camera (0.75 m up, tilted 10 deg down, +-45 deg vertical field)
  // sees the high panel and the low panel's upper row; the low panel's lower row lies below its
  // image. Seen, a valve is turned (the high panel's lower row, the low panel's upper row); unseen,
  // it ends not_found after the head's two full sweeps, not at the operator's timeout.
  const Paper paper;
  const Paper high_low = with_panels_at(paper, "[0.696, 0.487, 0.35]", "[0.696, -0.487, -0.05]", "high-low");
  const sim::Scene& scene = high_low.scene;
  ASSERT_NEAR(scene.panels[0].T_base_panel.translation().z(), 0.35, 1e-9);
  ASSERT_NEAR(scene.panels[1].T_base_panel.translation().z(), -0.05, 1e-9);

  struct Case {
    std::uint64_t seed;
    const char* valve;
    bool turned;
  };
  // left/a and left/b: the high panel's upper row, 0.46 m up, which the paper's looking camera
  // (0.45 m up, 0.9 rad down) sees 0.9 rad off its axis: looked at from the head's fix instead.
  for (const Case& k : {Case{3, "left/c", true}, Case{5, "right/a", true}, Case{8, "right/d", false},
                        Case{4, "left/a", true}, Case{6, "left/b", true}}) {
    SCOPED_TRACE(k.valve);
    const sim::Scene trial = one_job(high_low, k.seed, k.valve, kinematics::Direction::kClockwise);
    valved::RunOptions options;
    options.max_sim_time_s = 240.0;
    bool armed = false;
    options.on_transition = [&](double, const fsm::Transition& t, const fsm::ControlCore&) {
      armed = armed || t.to == fsm::State::kArmSearch;
    };
    valved::LockstepRunner runner(paper.config, paper.robot, trial, k.seed);
    const valved::TrialResult r = runner.run(options);
    ASSERT_EQ(r.commands.size(), 1u);
    const valved::CommandOutcome& o = r.commands[0];
    EXPECT_EQ(r.collisions, 0) << o.first_collision;
    if (k.turned) {
      EXPECT_TRUE(o.success) << o.reason;
      EXPECT_NEAR(std::abs(o.turned_deg), 90.0, 10.0);
    } else {
      EXPECT_FALSE(o.success);
      EXPECT_EQ(o.reason, "not_found");
      EXPECT_FALSE(armed);  // the head never saw it: no arm moved
      // Two full sweeps of the +-1.3 rad range at 0.4 rad/s from the middle: 6.5 rad, about 16 s.
      EXPECT_LT(o.finished_s, 30.0);
      EXPECT_NEAR(std::abs(o.turned_deg), 0.0, 1.0);
    }
  }
}

TEST(LockstepTrial, ACommandTheCoreRefusesIsJudgedAtOnceWithTheCoresReason) {
  // A quarter turn where the machine takes at most 45 deg: refused when sent, it is judged then,
  // not left waiting until the run gives up.
  Paper paper;
  paper.config.procedure.max_turn_deg = 45.0;
  const sim::Scene trial = one_job(paper, 1, "left/a", kinematics::Direction::kClockwise);
  ASSERT_GT(trial.schedule[0].angle, paper.config.procedure.max_turn_deg * M_PI / 180.0);
  valved::RunOptions options;
  options.max_sim_time_s = 240.0;
  valved::LockstepRunner runner(paper.config, paper.robot, trial, 1);
  const valved::TrialResult r = runner.run(options);
  ASSERT_EQ(r.commands.size(), 1u);
  EXPECT_FALSE(r.commands[0].success);
  EXPECT_EQ(r.commands[0].reason, "rejected: turn angle out of range");
  EXPECT_LT(r.commands[0].finished_s, 1.0);
  EXPECT_LT(r.sim_time_s, 1.0);
}
