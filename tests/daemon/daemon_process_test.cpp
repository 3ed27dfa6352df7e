// The real valved binary as a child process: SIGTERM while the arm moves and mid-approach (issue 7),
// and valvectl (issue 8) against the real daemon over DDS on loopback.
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "run_command.hpp"

namespace {

using Clock = std::chrono::steady_clock;

/// valved started with a pipe on its stdout+stderr.
class Child {
 public:
  explicit Child(const std::vector<std::string>& args) {
    int fds[2];
    if (::pipe(fds) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], 1);
      ::dup2(fds[1], 2);
      ::close(fds[0]);
      std::vector<char*> argv;
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    fd_ = fds[0];
  }
  ~Child() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (fd_ >= 0) ::close(fd_);
  }

  /// Reads output until it contains needle or timeout_s passes.
  bool wait_for_output(const std::string& needle, double timeout_s) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < end) {
      if (output_.find(needle) != std::string::npos) return true;
      if (!read_some(0.1)) break;
    }
    return output_.find(needle) != std::string::npos;
  }
  /// Waits for exit (reading output meanwhile); the exit code, or -1 on a signal / timeout.
  int wait_exit(double timeout_s) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < end) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        reaped_ = true;
        while (read_some(0.05)) {
        }
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      read_some(0.01);
    }
    return -1;
  }
  pid_t pid() const { return pid_; }
  const std::string& output() const { return output_; }

 private:
  bool read_some(double timeout_s) {
    fd_set set;
    FD_ZERO(&set);
    FD_SET(fd_, &set);
    timeval tv{0, static_cast<suseconds_t>(timeout_s * 1e6)};
    if (::select(fd_ + 1, &set, nullptr, nullptr, &tv) <= 0) return true;
    char buf[4096];
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n <= 0) return false;
    output_.append(buf, static_cast<std::size_t>(n));
    return true;
  }
  pid_t pid_ = -1;
  int fd_ = -1;
  bool reaped_ = false;
  std::string output_;
};

const std::string kValved = std::string(VALVED_BINARY_DIR) + "/bin/valved";

/// etc/valved.yaml with its relative paths made absolute and its own DDS robot id, so the test
/// does not answer for (or to) another daemon on the domain.
std::string test_config(const std::string& robot_id) {
  std::ifstream in(VALVED_SOURCE_DIR "/etc/valved.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string t = ss.str();
  auto replace = [&t](const std::string& from, const std::string& to) {
    const std::size_t at = t.find(from);
    if (at != std::string::npos) t.replace(at, from.size(), to);
  };
  // Keys the shipped file leaves at their defaults go in below their section's line (a section
  // the file does not have is added).
  auto set_in = [&t](const std::string& section, const std::string& keys) {
    const std::size_t at = t.find("\n" + section + ":");
    if (at == std::string::npos) {
      t += section + ":\n" + keys;
    } else {
      t.insert(t.find('\n', at + 1) + 1, keys);
    }
  };
  replace("model: robot/baxter.yaml", "model: " VALVED_SOURCE_DIR "/etc/robot/baxter.yaml");
  set_in("backend", "  scene: " VALVED_SOURCE_DIR "/etc/scenes/paper.yaml\n");
  set_in("dds",
         "  config: " VALVED_SOURCE_DIR "/etc/cyclonedds-loopback.xml\n  robot_id: " + robot_id + "\n");
  // The simulator's thread runs at normal priority next to other tests: one stall of it over the
  // default 0.1 s would be a robot_silent fault that holds the arm until an operator resumes, and
  // end these tests' jobs early. That fault has tests of its own (control_core_test).
  set_in("control", "  robot_state_timeout_s: 0.5\n");
  const std::string path =
      (std::filesystem::temp_directory_path() / (robot_id + "-" + std::to_string(::getpid()) + ".yaml"))
          .string();
  std::ofstream(path) << t;
  return path;
}

using ProcResult = testing_support::ProcessResult;
ProcResult run_shell(const std::string& command) {
  return testing_support::run_command(command);
}

TEST(ValvedProcess, SigtermWhileTheArmMovesZeroVelocityAndExit0WithinASecond) {
  // In real time (no acceleration): the arm starts moving once Head Search found the valve.
  const std::string config = test_config("daemon-sigterm-test");
  Child c({kValved, "--config", config, "--no-dds"});
  ASSERT_GT(c.pid(), 0);
  const bool moving = c.wait_for_output("-> arm_search", 90.0);
  ASSERT_TRUE(moving) << c.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // mid-motion to the looking pose
  const auto t0 = Clock::now();
  ASSERT_EQ(::kill(c.pid(), SIGTERM), 0);
  const int code = c.wait_exit(5.0);
  const double took = std::chrono::duration<double>(Clock::now() - t0).count();
  std::filesystem::remove(config);
  EXPECT_EQ(code, 0) << c.output();
  EXPECT_LT(took, 1.0) << c.output();
  EXPECT_NE(c.output().find("last command max |v| 0.000000 rad/s (zero velocity)"), std::string::npos)
      << c.output();
  EXPECT_NE(c.output().find("stopped on"), std::string::npos) << c.output();
}

TEST(ValvedProcess, SigtermMidApproachZeroVelocityAndExit0WithinASecond) {
  // The schedule's first valve (left/b) is reached on the straight line about 35 s in, so the test
  // runs in real time: --time-scale would save little and, on 2 shared cores, starve the hand
  // camera's render + vision of daemon time. SIGTERM handling does not read the joint-reading
  // timeout test_config raises.
  const std::string config = test_config("daemon-approach-test");
  Child c({kValved, "--config", config, "--no-dds"});
  ASSERT_GT(c.pid(), 0);
  // A detour to the other arm (the first one cannot reach) adds up to 50 s.
  const bool approaching = c.wait_for_output("-> approach ", 100.0);
  std::filesystem::remove(config);
  ASSERT_TRUE(approaching) << c.output();
  // The line (about 0.19 m at procedure.approach_speed_m_s 0.05, ramped from rest) lasts about
  // 5 s: 1 s in, the gripper moves toward the wheel.
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const auto t0 = Clock::now();
  ASSERT_EQ(::kill(c.pid(), SIGTERM), 0);
  const int code = c.wait_exit(5.0);
  const double took = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_EQ(code, 0) << c.output();
  EXPECT_LT(took, 1.0) << c.output();
  EXPECT_NE(c.output().find("stopped on"), std::string::npos) << c.output();
  EXPECT_NE(c.output().find("last command max |v| 0.000000 rad/s (zero velocity)"), std::string::npos)
      << c.output();
  // Still on the line when the signal came: the daemon prints every transition, those of its last
  // cycles too (the status thread drains them before it stops); none leaves approach.
  const std::string leaves_approach = "] approach" + std::string(22 - 8, ' ') + " -> ";  // "%-22s -> "
  EXPECT_EQ(c.output().find(leaves_approach), std::string::npos) << c.output();
}

TEST(ValvedProcess, ValvectlStatusJsonParsesAndARejectedCommandExits3WithStateUnchanged) {
  const std::string robot = "daemon-dds-test";
  const std::string config = test_config(robot);
  Child c({kValved, "--config", config});
  ASSERT_GT(c.pid(), 0);
  ASSERT_TRUE(c.wait_for_output("valved: running", 30.0)) << c.output();
  const std::string ctl = std::string(VALVED_BINARY_DIR) + "/bin/valvectl --config " + config + " --robot " +
                          robot + " --timeout 10 ";
  const ProcResult status = run_shell(
      ctl +
      "status --json | python3 -c 'import json,sys; d=json.load(sys.stdin); "
      "assert d[\"robot_id\"]==\"" +
      robot + "\", d; assert len(d[\"left\"][\"position_rad\"])==7; print(\"parsed\", d[\"state\"])'");
  EXPECT_EQ(status.exit_code, 0) << status.output;
  EXPECT_NE(status.output.find("parsed"), std::string::npos) << status.output;

  const ProcResult before =
      run_shell(ctl + "status --json | python3 -c 'import json,sys; print(json.load(sys.stdin)[\"state\"])'");
  const ProcResult rejected = run_shell(ctl + "target left/z");
  EXPECT_EQ(rejected.exit_code, 3) << rejected.output;
  EXPECT_NE(rejected.output.find("unknown valve left/z"), std::string::npos) << rejected.output;
  const ProcResult resume = run_shell(ctl + "resume");
  EXPECT_EQ(resume.exit_code, 3) << resume.output;
  const ProcResult after =
      run_shell(ctl + "status --json | python3 -c 'import json,sys; print(json.load(sys.stdin)[\"state\"])'");
  // The schedule may move the state on its own; a rejection never does: compare the early steps.
  EXPECT_EQ(before.exit_code, 0);
  EXPECT_EQ(after.exit_code, 0);
  EXPECT_TRUE(after.output == before.output || after.output.find("search") != std::string::npos)
      << before.output << " / " << after.output;
  const ProcResult accepted = run_shell(ctl + "light left/a");
  EXPECT_EQ(accepted.exit_code, 0) << accepted.output;

  ::kill(c.pid(), SIGTERM);
  EXPECT_EQ(c.wait_exit(10.0), 0) << c.output();
  std::filesystem::remove(config);
}

TEST(ValvedProcess, ValvectlLightTargetAndWatchShowTheSixStepsOfTheRealDaemon) {
  // The real daemon with its simulator, in real time, and a scene whose operator lights nothing
  // for 1000 s: the valve is lit and targeted by valvectl, in other processes, over DDS.
  const std::string robot = "daemon-watch-test";
  const std::string config = test_config(robot);
  std::ifstream scene_in(VALVED_SOURCE_DIR "/etc/scenes/paper.yaml");
  std::stringstream scene_ss;
  scene_ss << scene_in.rdbuf();
  std::string scene = scene_ss.str();
  for (const char* at : {"at_s: 0,", "at_s: 60,", "at_s: 120,"}) {
    for (std::size_t pos = scene.find(at); pos != std::string::npos; pos = scene.find(at)) {
      scene.replace(pos, std::string(at).size(), "at_s: 1000,");
    }
  }
  const std::string scene_path =
      (std::filesystem::temp_directory_path() / (robot + "-" + std::to_string(::getpid()) + "-scene.yaml"))
          .string();
  std::ofstream(scene_path) << scene;
  {
    std::ifstream in(config);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string t = ss.str();
    const std::string from = VALVED_SOURCE_DIR "/etc/scenes/paper.yaml";
    t.replace(t.find(from), from.size(), scene_path);
    std::ofstream(config) << t;
  }
  Child c({kValved, "--config", config});
  ASSERT_GT(c.pid(), 0);
  ASSERT_TRUE(c.wait_for_output("valved: running", 30.0)) << c.output();
  const std::string ctl = std::string(VALVED_BINARY_DIR) + "/bin/valvectl --config " + config + " --robot " +
                          robot + " --timeout 10 ";
  ProcResult watch;
  std::thread watcher([&] { watch = run_shell(ctl + "watch --until wait --duration 200"); });
  std::this_thread::sleep_for(std::chrono::seconds(2));  // the watcher has joined the domain
  const ProcResult light = run_shell(ctl + "light left/b");
  EXPECT_EQ(light.exit_code, 0) << light.output;
  const ProcResult target = run_shell(ctl + "target left/b:cw:90");
  EXPECT_EQ(target.exit_code, 0) << target.output;
  watcher.join();
  EXPECT_EQ(watch.exit_code, 0) << watch.output;
  // The six steps in their order, each as a transition valvectl printed.
  std::size_t at = 0;
  for (const char* step :
       {"-> head_search", "-> arm_search", "-> zoom_centralization", "-> pose_estimation",
        "-> alignment_corrections", "-> approach", "-> turn", "-> retract", "-> return", "-> wait"}) {
    const std::size_t found = watch.output.find(step, at);
    ASSERT_NE(found, std::string::npos) << step << " missing after offset " << at << " in\n" << watch.output;
    at = found;
  }
  const ProcResult status =
      run_shell(ctl + "status --json | python3 -c 'import json,sys; print(json.load(sys.stdin)[\"state\"])'");
  EXPECT_EQ(status.exit_code, 0) << status.output;
  ::kill(c.pid(), SIGTERM);
  EXPECT_EQ(c.wait_exit(10.0), 0) << c.output();
  std::filesystem::remove(config);
  std::filesystem::remove(scene_path);
}

}  // namespace
