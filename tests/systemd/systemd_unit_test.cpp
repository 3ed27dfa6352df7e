// The shipped unit passes `systemd-analyze verify` and stays under an exposure threshold of
// `systemd-analyze security --offline=yes`, with and without the USB camera drop-in.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;

// The exposure score systemd-analyze gives the unit is 1.8 (0 = locked down, 10 = unprotected);
// a real-time daemon on the network cannot reach 0 (it needs CAP_SYS_NICE, SCHED_FIFO, AF_INET).
constexpr double kMaxExposure = 2.5;
constexpr const char* kInstalledExec = "/usr/bin/valved --config ${VALVED_CONFIG}";

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct CommandResult {
  int status = -1;
  std::string output;
};

CommandResult run(const std::string& command) {
  CommandResult r;
  std::FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) r.output.append(buffer, n);
  const int status = pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string systemd_analyze() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const fs::path candidate = fs::path(dir) / "systemd-analyze";
    if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return {};
}

// Values of every `Key=` line of the unit (a key may repeat).
std::vector<std::string> values(const std::string& unit, const std::string& key) {
  std::vector<std::string> out;
  std::istringstream in(unit);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + "=", 0) == 0) out.push_back(line.substr(key.size() + 1));
  }
  return out;
}

std::set<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::set<std::string> out;
  for (std::string w; in >> w;) out.insert(w);
  return out;
}

class SystemdUnit : public ::testing::Test {
 protected:
  void SetUp() override {
    analyze_ = systemd_analyze();
    unit_ = read_file(fs::path(VALVED_SOURCE_DIR) / "systemd" / "valved.service");
    ASSERT_FALSE(unit_.empty()) << "systemd/valved.service missing";
    dir_ = fs::temp_directory_path() / ("valved-unit-test-" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // A copy of the unit whose ExecStart runs the built binary (verify checks the path exists),
  // optionally with a drop-in's [Service] lines appended as systemd would merge them.
  fs::path testable_copy(const std::string& dropin = {}) {
    std::string text = unit_;
    const std::string installed = "ExecStart=/usr/bin/valved ";
    const std::size_t at = text.find(installed);
    EXPECT_NE(at, std::string::npos);
    if (at != std::string::npos)
      text.replace(at, installed.size(), std::string("ExecStart=") + VALVED_EXE + " ");
    if (!dropin.empty()) {
      const std::size_t install = text.find("\n[Install]");
      std::string service_lines = dropin.substr(dropin.find("[Service]") + 9);
      text.insert(install == std::string::npos ? text.size() : install, "\n" + service_lines);
    }
    const fs::path p = dir_ / "valved.service";
    std::ofstream(p) << text;
    return p;
  }

  void expect_verifies(const fs::path& unit) {
    const CommandResult r = run(analyze_ + " verify --man=no '" + unit.string() + "'");
    EXPECT_EQ(r.status, 0) << r.output;
    // Complaints about the unit name it; noise about unrelated host units does not.
    EXPECT_EQ(r.output.find("valved"), std::string::npos) << r.output;
  }

  double exposure(const fs::path& unit) {
    const CommandResult r = run(analyze_ + " security --offline=yes --no-pager '" + unit.string() + "'");
    std::smatch m;
    const std::regex overall(R"(Overall exposure level for valved\.service:\s*([0-9.]+))");
    if (!std::regex_search(r.output, m, overall)) {
      ADD_FAILURE() << "no exposure level in:\n" << r.output;
      return 10.0;
    }
    return std::stod(m[1].str());
  }

  std::string analyze_;
  std::string unit_;
  fs::path dir_;
};

TEST_F(SystemdUnit, DeclaresANotifyServiceWithWatchdogRestartAndOnlyTheRealTimeCapabilities) {
  EXPECT_EQ(values(unit_, "Type"), std::vector<std::string>{"notify"});
  EXPECT_EQ(values(unit_, "Restart"), std::vector<std::string>{"on-failure"});
  ASSERT_EQ(values(unit_, "WatchdogSec").size(), 1u);
  EXPECT_EQ(values(unit_, "ExecStart"), std::vector<std::string>{kInstalledExec});
  EXPECT_EQ(values(unit_, "User"), std::vector<std::string>{"valved"});
  const std::set<std::string> rt_caps{"CAP_SYS_NICE", "CAP_IPC_LOCK"};
  ASSERT_EQ(values(unit_, "CapabilityBoundingSet").size(), 1u);
  EXPECT_EQ(words(values(unit_, "CapabilityBoundingSet")[0]), rt_caps);
  ASSERT_EQ(values(unit_, "AmbientCapabilities").size(), 1u);
  EXPECT_EQ(words(values(unit_, "AmbientCapabilities")[0]), rt_caps);
  // Hardening that would silently break the daemon must stay off.
  for (const char* key : {"RestrictRealtime", "PrivateUsers", "PrivateNetwork", "IPAddressDeny"}) {
    for (const std::string& v : values(unit_, key)) EXPECT_NE(v, "yes") << key;
  }
  for (const char* key : {"ProtectSystem", "ProtectHome", "PrivateTmp", "NoNewPrivileges",
                          "MemoryDenyWriteExecute", "RestrictAddressFamilies", "SystemCallFilter"}) {
    EXPECT_FALSE(values(unit_, key).empty()) << key << "= missing";
  }
  EXPECT_EQ(values(unit_, "ProtectSystem"), std::vector<std::string>{"strict"});
  EXPECT_EQ(words(values(unit_, "RestrictAddressFamilies").at(0)),
            (std::set<std::string>{"AF_UNIX", "AF_INET", "AF_INET6", "AF_NETLINK"}));
}

TEST_F(SystemdUnit, TakesTheConfigPathFromAnEnvironmentFileWhoseExampleNamesAValidConfig) {
  EXPECT_EQ(values(unit_, "EnvironmentFile"), std::vector<std::string>{"-/etc/default/valved"});
  EXPECT_EQ(values(unit_, "Environment"), std::vector<std::string>{"VALVED_CONFIG=/etc/valved/valved.yaml"});
  // The example systemd/valved.env names the robot's config, installed from etc/; it checks.
  const std::string env = read_file(fs::path(VALVED_SOURCE_DIR) / "systemd" / "valved.env");
  const std::string key = "\nVALVED_CONFIG=/etc/valved/";
  const std::size_t at = env.find(key);
  ASSERT_NE(at, std::string::npos) << env;
  const std::string name = env.substr(at + key.size(), env.find('\n', at + 1) - at - key.size());
  EXPECT_EQ(name, "valved-baxter.yaml");
  const CommandResult r =
      run(std::string(VALVED_EXE) + " --check-config '" + VALVED_SOURCE_DIR + "/etc/" + name + "' 2>&1");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("kind: dds"), std::string::npos) << r.output;
}

TEST_F(SystemdUnit, PassesSystemdAnalyzeVerify) {
  if (analyze_.empty()) GTEST_SKIP() << "systemd-analyze not installed";
  ASSERT_EQ(access(VALVED_EXE, X_OK), 0) << VALVED_EXE << " not built";
  expect_verifies(testable_copy());
}

TEST_F(SystemdUnit, ExposureScoreStaysBelowTheThreshold) {
  if (analyze_.empty()) GTEST_SKIP() << "systemd-analyze not installed";
  const double score = exposure(testable_copy());
  std::printf("systemd-analyze security exposure: %.1f (threshold %.1f)\n", score, kMaxExposure);
  RecordProperty("exposure", std::to_string(score));
  EXPECT_LE(score, kMaxExposure);
}

TEST_F(SystemdUnit, UsbCameraDropInVerifiesAndOpensOnlyVideoDevices) {
  if (analyze_.empty()) GTEST_SKIP() << "systemd-analyze not installed";
  const std::string dropin = read_file(fs::path(VALVED_SOURCE_DIR) / "systemd" / "usb-camera.conf");
  ASSERT_NE(dropin.find("[Service]"), std::string::npos);
  EXPECT_EQ(values(dropin, "DeviceAllow"), std::vector<std::string>{"char-video4linux rw"});
  const fs::path unit = testable_copy(dropin);
  expect_verifies(unit);
  const double score = exposure(unit);
  std::printf("exposure with usb-camera.conf: %.1f\n", score);
  EXPECT_LE(score, kMaxExposure + 0.5);
}

}  // namespace
