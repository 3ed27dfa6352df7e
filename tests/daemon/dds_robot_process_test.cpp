// The robot over DDS through two real processes (issue 22): valve-simbot plays Baxter on its
// topics, valved runs with backend.kind: dds, both on the loopback Cyclone configuration; the
// operator is valvectl (and a DdsClient here, for event time stamps). The cameras come over DDS
// too: the simbot serves its world's images, the daemon asks for the two a step needs.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include "child_process.hpp"
#include "daemon/config/config.hpp"
#include "daemon/dds/dds_client.hpp"
#include "run_command.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using testing_support::ChildProcess;

const std::string kValved = std::string(VALVED_BINARY_DIR) + "/bin/valved";
const std::string kSimbot = std::string(VALVED_BINARY_DIR) + "/bin/valve-simbot";

/// etc/valved.yaml for the DDS backend: absolute paths, its own robot id and topic prefix (so
/// tests running at once do not hear each other), the given joint-state timeout, and a scene
/// where only left/b lights (at once). The cameras come over DDS from valve-simbot's world.
struct TestConfig {
  std::string path, robot;
};
TestConfig dds_config(const std::string& name, double robot_state_timeout_s) {
  std::ifstream in(VALVED_SOURCE_DIR "/etc/valved.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string t = ss.str();
  const std::string robot = name + "-" + std::to_string(::getpid());
  auto set_in = [&t](const std::string& section, const std::string& keys) {
    const std::size_t at = t.find("\n" + section + ":");
    if (at == std::string::npos) {
      t += section + ":\n" + keys;
    } else {
      t.insert(t.find('\n', at + 1) + 1, keys);
    }
  };
  const std::string model = "model: robot/baxter.yaml";
  t.replace(t.find(model), model.size(), "model: " VALVED_SOURCE_DIR "/etc/robot/baxter.yaml");
  std::string topics = "  topics:\n";
  for (const auto& [key, tail] : {std::pair<const char*, const char*>{"joint_states", "joint_states"},
                                  {"left_command", "limb/left/joint_command"},
                                  {"right_command", "limb/right/joint_command"},
                                  {"head_command", "head/command_head_pan"},
                                  {"head_state", "head/head_state"},
                                  {"robot_state", "state"}}) {
    std::string id = robot;
    for (char& ch : id) ch = ch == '-' ? '_' : ch;
    topics += std::string("    ") + key + ": rt/" + id + "/robot/" + tail + "\n";
  }
  set_in("backend", "  kind: dds\n  scene: " VALVED_SOURCE_DIR "/etc/scenes/paper.yaml\n" + topics);
  set_in("dds", "  config: " VALVED_SOURCE_DIR "/etc/cyclonedds-loopback.xml\n  robot_id: " + robot + "\n");
  set_in("control", "  robot_state_timeout_s: " + std::to_string(robot_state_timeout_s) + "\n");
  // The cameras over DDS as valve-simbot serves them, on this test's own topics.
  std::string id = robot;
  for (char& ch : id) ch = ch == '-' ? '_' : ch;
  set_in("cameras", "  head: {device: dds, topic: rt/" + id +
                        "/cameras/head_camera/image}\n  left_hand: {device: dds, topic: rt/" + id +
                        "/cameras/left_hand_camera/image}\n  right_hand: {device: dds, topic: rt/" + id +
                        "/cameras/right_hand_camera/image}\n  request_topic: rt/" + id +
                        "/valved/camera_request\n");
  const std::string path = (std::filesystem::temp_directory_path() / (robot + ".yaml")).string();
  // The paper scene with one valve lit from the start (left/b), the others not for 1000 s.
  std::ifstream scene_in(VALVED_SOURCE_DIR "/etc/scenes/paper.yaml");
  std::stringstream scene_ss;
  scene_ss << scene_in.rdbuf();
  std::string scene = scene_ss.str();
  for (const char* at : {"at_s: 0, valve: right/c", "at_s: 60,", "at_s: 120,"}) {
    const std::size_t pos = scene.find(at);
    if (pos != std::string::npos) scene.replace(pos, std::string(at).find(','), "at_s: 1000");
  }
  std::ofstream(path + ".scene.yaml") << scene;
  const std::string paper = VALVED_SOURCE_DIR "/etc/scenes/paper.yaml";
  t.replace(t.find(paper), paper.size(), path + ".scene.yaml");
  std::ofstream(path) << t;
  return {path, robot};
}

testing_support::ProcessResult valvectl(const TestConfig& c, const std::string& args) {
  return testing_support::run_command(std::string(VALVED_BINARY_DIR) + "/bin/valvectl --config " + c.path +
                                      " --robot " + c.robot + " --timeout 10 " + args);
}

std::string state_of(const TestConfig& c) {
  const auto r =
      valvectl(c,
               "status --json | python3 -c 'import json,sys; d=json.load(sys.stdin); print(d[\"state\"], "
               "\",\".join(d[\"faults\"]))'");
  return r.output;
}

/// The simbot's --report: when each command that moved something came (simbot time).
std::vector<double> motion_times(const std::string& report_path) {
  std::ifstream in(report_path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string t = ss.str();
  std::vector<double> out;
  const std::size_t at = t.find("\"motion_t\": [");
  if (at == std::string::npos) return out;
  std::istringstream list(t.substr(at + 13, t.find(']', at) - at - 13));
  std::string item;
  while (std::getline(list, item, ',')) out.push_back(std::stod(item));
  return out;
}
/// A transition as valved prints it ("%-22s -> %-22s (%s)").
std::string transition(const std::string& from, const std::string& to, const std::string& reason) {
  auto pad = [](std::string x) { return x + std::string(x.size() < 22 ? 22 - x.size() : 0, ' '); };
  return pad(from) + " -> " + pad(to) + " (" + reason + ")";
}

int motions_between(const std::vector<double>& t, double from, double to) {
  int n = 0;
  for (double x : t) n += x >= from && x <= to ? 1 : 0;
  return n;
}

/// simbot then valved, both running and the daemon idle on a ready robot.
struct Pair {
  Pair(const TestConfig& c, std::vector<std::string> simbot_args)
      : bot([&] {
          std::vector<std::string> a{kSimbot, "--config", c.path, "--report", c.path + ".report.json"};
          a.insert(a.end(), simbot_args.begin(), simbot_args.end());
          return a;
        }()),
        daemon({kValved, "--config", c.path}) {}
  ChildProcess bot;
  ChildProcess daemon;
};

TEST(DdsRobotProcess, SimbotKilledTheDaemonFaultsRobotSilentWithinATenthOfASecond) {
  const TestConfig c = dds_config("dds-kill", 0.06);
  ChildProcess bot({kSimbot, "--config", c.path});
  ASSERT_TRUE(bot.wait_for_output("valve-simbot: running", 30.0)) << bot.output();
  ChildProcess daemon({kValved, "--config", c.path});
  ASSERT_TRUE(daemon.wait_for_output("valved: running (dds backend", 30.0)) << daemon.output();
  valved::Config config = valved::load_config(c.path);
  valved::DdsClient client(config.dds);
  const auto until = Clock::now() + std::chrono::seconds(20);
  bool ready = false;
  while (!ready && Clock::now() < until) {
    const auto st = client.status(c.robot, 1.0);
    // Idle, or a fault the noisy machine latched before (a stall over 3 periods): either way
    // the reading is fresh now, and the fault asked for is the next one.
    ready = st && st->snapshot.fault_count == 0;
  }
  ASSERT_TRUE(ready) << daemon.output();
  while (client.next_event(c.robot, 0.2)) {
  }
  const std::int64_t killed_ns = [] {
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  }();
  bot.kill_now();
  std::int64_t fault_ns = 0;
  const auto end = Clock::now() + std::chrono::seconds(5);
  while (fault_ns == 0 && Clock::now() < end) {
    const auto e = client.next_event(c.robot, 0.5);
    if (e && e->event.kind == valved::EventKind::kFault &&
        std::string(e->event.reason.view()).find("robot_silent") != std::string::npos)
      fault_ns = e->event.stamp_ns;
  }
  ASSERT_NE(fault_ns, 0) << "no robot_silent event\n" << daemon.output();
  const double after_s = 1e-9 * static_cast<double>(fault_ns - killed_ns);
  EXPECT_GE(after_s, 0.0);
  EXPECT_LT(after_s, 0.1) << daemon.output();
  std::printf("robot_silent %.1f ms after the simbot was killed\n", after_s * 1e3);
  ::kill(daemon.pid(), SIGTERM);
  EXPECT_EQ(daemon.wait_exit(10.0), 0) << daemon.output();
  for (const auto& f : {c.path, c.path + ".scene.yaml"}) std::filesystem::remove(f);
}

/// A number of the simbot's verdict ("\"estop_t\": 41.2" -> 41.2); NaN when the key is absent.
double verdict_number(const std::string& verdict, const std::string& key) {
  const std::size_t at = verdict.find("\"" + key + "\": ");
  if (at == std::string::npos) return std::nan("");
  return std::stod(verdict.substr(at + key.size() + 4));
}

TEST(DdsRobotProcess, EstopMidTurnPausesTheJobNamedAndResumeOnAReadyRobotEndsTheTurnOnceAtItsAngle) {
  // The e-stop once the simbot's world has the wheel 30 deg into the 90 (mid-turn, judged there),
  // released and the robot re-enabled 4 s later.
  const TestConfig c = dds_config("dds-estop", 0.5);
  Pair p(c, {"--estop-when-turning", "30", "--estop-for", "4"});
  ASSERT_TRUE(p.daemon.wait_for_output("valved: running (dds backend", 30.0)) << p.daemon.output();
  const auto target = valvectl(c, "target left/b:cw:90");
  ASSERT_EQ(target.exit_code, 0) << target.output;
  ASSERT_TRUE(p.daemon.wait_for_output(transition("approach", "turn", "inserted"), 180.0))
      << p.daemon.output();
  const std::size_t turning = p.daemon.output().find(transition("approach", "turn", "inserted"));
  ASSERT_TRUE(p.daemon.wait_for_output("FAULT: robot_estop", 20.0, turning)) << p.daemon.output();
  // Still in the turn when it came: the daemon paused the turn itself for the robot.
  EXPECT_TRUE(p.daemon.wait_for_output(transition("turn", "paused", "pause_command"), 2.0, turning))
      << p.daemon.output();
  const std::string held = state_of(c);
  EXPECT_EQ(held.rfind("paused", 0), 0u) << held;
  EXPECT_NE(held.find("robot_estop"), std::string::npos) << held;
  const auto refused = valvectl(c, "resume");
  EXPECT_EQ(refused.exit_code, 3) << refused.output;
  EXPECT_NE(refused.output.find("robot_estop"), std::string::npos) << refused.output;
  // Released and enabled: the fault goes, the job stays paused until the operator says.
  const auto until = Clock::now() + std::chrono::seconds(15);
  std::string s = state_of(c);
  while (s.find("robot_estop") != std::string::npos && Clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    s = state_of(c);
  }
  ASSERT_EQ(s.find("robot_estop"), std::string::npos) << s;
  std::this_thread::sleep_for(std::chrono::seconds(1));
  EXPECT_EQ(state_of(c).rfind("paused", 0), 0u) << state_of(c);
  const std::size_t mark = p.daemon.output().size();
  const auto resumed = valvectl(c, "resume");
  EXPECT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_TRUE(p.daemon.wait_for_output(transition("paused", "turn", "resume_command"), 5.0, mark))
      << p.daemon.output();
  // The rest of the turn, then out of the wheel.
  ASSERT_TRUE(p.daemon.wait_for_output(transition("turn", "retract", "turned"), 60.0, mark))
      << p.daemon.output();
  ASSERT_TRUE(p.daemon.wait_for_output(transition("retract", "return", "retracted"), 60.0, mark))
      << p.daemon.output();
  // SIGTERM while the arm goes back: the daemon's last word to both limbs is zero.
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  ::kill(p.daemon.pid(), SIGTERM);
  EXPECT_EQ(p.daemon.wait_exit(10.0), 0) << p.daemon.output();
  EXPECT_NE(p.daemon.output().find("last command max |v| 0.000000 rad/s (zero velocity)"), std::string::npos)
      << p.daemon.output();
  ::kill(p.bot.pid(), SIGTERM);
  ASSERT_EQ(p.bot.wait_exit(10.0), 0) << p.bot.output();
  const std::string& out = p.bot.output();
  const std::string v = out.substr(out.find("valve-simbot: verdict"));
  for (const char* limb : {"\"left\": {", "\"right\": {"}) {
    const std::size_t at = v.find(limb);
    ASSERT_NE(at, std::string::npos) << v;
    const std::string rec = v.substr(at, v.find('}', at) - at);
    EXPECT_NE(rec.find("\"last_max_abs\": 0,"), std::string::npos) << rec;
  }
  // The world's record: pressed mid-turn on left/b, the wheel turned once to the asked angle
  // (clockwise is negative; the scene judges within 10 deg: a re-issued whole turn ends near
  // 120), with no contact.
  EXPECT_NE(v.find("\"estop_valve\": \"left/b\""), std::string::npos) << v;
  const double at_press_deg = verdict_number(v, "estop_valve_deg");
  EXPECT_LE(at_press_deg, -30.0) << v;
  EXPECT_GT(at_press_deg, -80.0) << v;
  EXPECT_NEAR(verdict_number(v, "left/b"), -90.0, 10.0) << v << "\n" << p.daemon.output();
  EXPECT_NE(v.find("\"collisions\": 0,"), std::string::npos) << v;
  // Nothing that moves reached the robot from the daemon's delivery delay after the press to the
  // release (the fault shown, the job paused); the turn moved before it and after the resume.
  const double estop_t = verdict_number(v, "estop_t");
  const double release_t = verdict_number(v, "release_t");
  ASSERT_GT(estop_t, 0.0) << v;
  ASSERT_NEAR(release_t - estop_t, 4.0, 0.1) << v;  // --estop-for 4, seen by a 1 ms loop
  const auto motions = motion_times(c.path + ".report.json");
  EXPECT_GT(motions_between(motions, estop_t - 1.0, estop_t), 0) << "the turn did not move before the e-stop";
  EXPECT_EQ(motions_between(motions, estop_t + 0.1, release_t), 0)
      << "a command moved the robot in its e-stop";
  EXPECT_GT(motions_between(motions, release_t, 1e9), 0) << "the resumed turn did not move";
  std::printf("e-stop with left/b at %.1f deg (%.2f s to %.2f s), left/b ends at %.1f deg\n", at_press_deg,
              estop_t, release_t, verdict_number(v, "left/b"));
  for (const auto& f : {c.path, c.path + ".report.json", c.path + ".scene.yaml"}) std::filesystem::remove(f);
}

/// Starts a job, waits for the fault the simbot's injection causes, checks it holds 2.5 s later
/// (the test's time), and leaves the daemon there.
void fault_after_target(const TestConfig& c, ChildProcess& daemon, std::size_t& mark, const char* fault) {
  const auto stop = valvectl(c, "stop");
  EXPECT_EQ(stop.exit_code, 0) << stop.output;
  const auto target = valvectl(c, "target left/b:cw:90");
  ASSERT_EQ(target.exit_code, 0) << target.output;
  ASSERT_TRUE(daemon.wait_for_output("-> head_search", 10.0, mark)) << daemon.output();
  ASSERT_TRUE(daemon.wait_for_output(fault, 30.0, mark)) << fault << "\n" << daemon.output();
  mark = daemon.output().find(fault, mark) + 1;
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  EXPECT_EQ(state_of(c).rfind("fault", 0), 0u) << state_of(c);
}

void expect_still_after(const std::vector<double>& motions, double at) {
  EXPECT_GT(motions_between(motions, at - 2.0, at), 0) << "nothing was moving before " << at << " s";
  // From half a second on: on two loaded cores the bad sample reaches the daemon, and the daemon's
  // zero reaches the robot, up to a few hundred ms after it was sent (the fault itself is asserted
  // by its name above); what must hold is that nothing moves once it has.
  EXPECT_EQ(motions_between(motions, at + 0.5, at + 3.0), 0)
      << "a command moved the robot after " << at << " s";
}

TEST(DdsRobotProcess, NanAndJumpFaultRobotReadingBadAndNothingMovesUntilTheOperatorStartsAgain) {
  // Bad readings from the simbot at 7 s (a NaN) and 13 s (left_s0 0.5 rad off); after each the
  // test waits 2.5 s, checks the fault holds, and starts again (stop, target).
  const TestConfig c = dds_config("dds-bad", 0.5);
  Pair p(c, {"--nan-at", "7", "--jump-at", "13"});
  ASSERT_TRUE(p.daemon.wait_for_output("valved: running (dds backend", 30.0)) << p.daemon.output();
  std::size_t mark = 0;
  fault_after_target(c, p.daemon, mark, "FAULT: robot_reading_bad");
  fault_after_target(c, p.daemon, mark, "FAULT: robot_reading_bad");
  ::kill(p.daemon.pid(), SIGTERM);
  EXPECT_EQ(p.daemon.wait_exit(10.0), 0) << p.daemon.output();
  ::kill(p.bot.pid(), SIGTERM);
  EXPECT_EQ(p.bot.wait_exit(10.0), 0) << p.bot.output();
  const auto motions = motion_times(c.path + ".report.json");
  expect_still_after(motions, 7.0);
  expect_still_after(motions, 13.0);
  for (const auto& f : {c.path, c.path + ".report.json", c.path + ".scene.yaml"}) std::filesystem::remove(f);
}

TEST(DdsRobotProcess, JointStatesOlderThanThreePeriodsFaultRobotSilentAndNothingMoves) {
  // control.robot_state_timeout_s 0.06 (3 periods, as etc/valved-baxter.yaml); the simbot's
  // joint states stop at 7 s for 0.5 s.
  const TestConfig c = dds_config("dds-silent", 0.06);
  Pair p(c, {"--silent-at", "7", "--silent-for", "0.5"});
  ASSERT_TRUE(p.daemon.wait_for_output("valved: running (dds backend", 30.0)) << p.daemon.output();
  std::size_t mark = 0;
  fault_after_target(c, p.daemon, mark, "FAULT: robot_silent");
  ::kill(p.daemon.pid(), SIGTERM);
  EXPECT_EQ(p.daemon.wait_exit(10.0), 0) << p.daemon.output();
  ::kill(p.bot.pid(), SIGTERM);
  EXPECT_EQ(p.bot.wait_exit(10.0), 0) << p.bot.output();
  expect_still_after(motion_times(c.path + ".report.json"), 7.0);
  for (const auto& f : {c.path, c.path + ".report.json", c.path + ".scene.yaml"}) std::filesystem::remove(f);
}

TEST(DdsRobotProcess, ValvectlTargetTurnsOneValveJudgedByTheSimbotsWorld) {
  // The whole procedure over DDS: left/b, 90 deg clockwise, asked with valvectl; the verdict is
  // the simbot world's wheel angle, its collision count and both arms at rest (an e-stop in the
  // middle of the turn: EstopMidTurn... above).
  const TestConfig c = dds_config("dds-e2e", 0.5);
  Pair p(c, {});
  ASSERT_TRUE(p.daemon.wait_for_output("valved: running (dds backend", 30.0)) << p.daemon.output();
  const auto target = valvectl(c, "target left/b:cw:90");
  ASSERT_EQ(target.exit_code, 0) << target.output;
  ASSERT_TRUE(p.daemon.wait_for_output("s] valve left/b ", 180.0)) << p.daemon.output();
  EXPECT_TRUE(p.daemon.wait_for_output("valve left/b success (job_done)", 1.0)) << p.daemon.output();
  EXPECT_TRUE(p.daemon.wait_for_output("-> idle", 20.0)) << p.daemon.output();
  ::kill(p.daemon.pid(), SIGTERM);
  EXPECT_EQ(p.daemon.wait_exit(10.0), 0) << p.daemon.output();
  ::kill(p.bot.pid(), SIGTERM);
  ASSERT_EQ(p.bot.wait_exit(10.0), 0) << p.bot.output();
  const std::string& v = p.bot.output();
  const std::size_t at = v.find("\"left/b\": ");
  ASSERT_NE(at, std::string::npos) << v;
  const double angle_deg = std::stod(v.substr(at + 10));
  // Clockwise seen from the robot is a negative wheel angle (+ = ccw from the front); the scene
  // judges within 10 deg.
  EXPECT_NEAR(std::abs(angle_deg), 90.0, 10.0) << v << "\n" << p.daemon.output();
  EXPECT_NE(v.find("\"collisions\": 0,"), std::string::npos) << v;
  EXPECT_NE(v.find("\"arms_at_rest\": true"), std::string::npos) << v;
  std::printf("%s\n", v.substr(v.find("valve-simbot: verdict")).substr(0, 400).c_str());
  for (const auto& f : {c.path, c.path + ".report.json", c.path + ".scene.yaml"}) std::filesystem::remove(f);
}

}  // namespace
