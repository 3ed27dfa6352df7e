// DDS Security end to end. A throwaway PKI is made with the openssl command line
// (make_test_pki.sh: identity CA, permissions CA, identities "daemon" and "operator", signed
// governance and permissions, and a rogue PKI with an "intruder"); the endpoint in this process
// runs as "daemon"; valvectl and dds_probe, in processes of their own, join as "operator", with
// no security, with the rogue CA's identity, or with a certificate its CA never signed. Only
// the operator reads status and gets commands through. Missing openssl or missing Cyclone
// security plugins fail every test here with the reason: they are dependencies, not options.
#include "daemon/dds/dds_security.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "daemon/config/config.hpp"
#include "daemon/config/config_error.hpp"
#include "daemon/dds/dds_endpoint.hpp"
#include "daemon/dds/dds_participant.hpp"
#include "run_command.hpp"
#include "stand_in_core.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// A domain of its own: the other DDS tests' unsecured daemons on domain 0 would otherwise answer
// the unsecured probe, and prove nothing about this one.
constexpr int kDomain = 17;
constexpr const char* kRobot = "secure-baxter";

using testing_support::ProcessResult;
ProcessResult run(const std::string& command) {
  return testing_support::run_command(command);
}

using Keys = std::vector<std::pair<std::string, std::string>>;

// The security keys of one identity in the PKI (paths relative to the config file, in dir).
Keys identity(const std::string& sub, const std::string& name, bool enabled = true) {
  const std::string d = sub.empty() ? "" : sub + "/";
  return {{"enabled", enabled ? "true" : "false"},
          {"identity_ca", d + "identity_ca.pem"},
          {"identity_certificate", d + name + "_cert.pem"},
          {"private_key", d + name + "_key.pem"},
          {"permissions_ca", d + "permissions_ca.pem"},
          {"governance", d + "governance.p7s"},
          {"permissions", d + "permissions.p7s"}};
}

// A valved.yaml on kDomain, with a dds.security section when keys are given.
std::string config_text(const Keys& security, const std::string& robot = kRobot) {
  const std::string src = VALVED_SOURCE_DIR;
  std::string t = "robot:\n  model: " + src + "/etc/robot/baxter.yaml\n" + "backend:\n  scene: " + src +
                  "/etc/scenes/paper.yaml\n" + "dds:\n  domain_id: " + std::to_string(kDomain) +
                  "\n  config: " + src + "/etc/cyclonedds-loopback.xml\n  robot_id: " + robot +
                  "\n  status_rate_hz: 20\n";
  if (!security.empty()) {
    t += "  security:\n";
    for (const auto& [k, v] : security) t += "    " + k + ": " + v + "\n";
  }
  return t;
}

// 1-based line of the first line starting with `prefix`.
int line_of(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.rfind(prefix, 0) == 0) return n;
  }
  return 0;
}

// The PKI and the configs of every participant, made once for the whole run.
class Pki {
 public:
  static const Pki& get() {
    static const Pki pki;
    return pki;
  }
  ~Pki() {
    std::error_code ec;
    if (!dir.empty()) fs::remove_all(dir, ec);
  }

  std::string error;  ///< why there is no PKI (empty: there is one)
  fs::path dir;
  std::string daemon, operator_, plain, rogue, forged;  ///< config files

 private:
  Pki() {
    if (run("openssl version").exit_code != 0) {
      error = "the openssl command is not installed (scripts/install-deps installs it)";
      return;
    }
    try {
      (void)valved::dds_security_plugin_dir({});
    } catch (const std::exception& e) {
      error = e.what();
      return;
    }
    std::string tmpl = (fs::temp_directory_path() / "valved-dds-security-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) {
      error = "mkdtemp failed";
      return;
    }
    dir = tmpl;
    const ProcessResult made = run(std::string(VALVED_SOURCE_DIR) + "/tests/dds/make_test_pki.sh " +
                                   dir.string() + " " + std::to_string(kDomain));
    if (made.exit_code != 0) {
      error = "make_test_pki.sh failed:\n" + made.output;
      return;
    }
    auto write = [&](const char* name, const std::string& text) {
      const fs::path p = dir / name;
      std::ofstream(p) << text;
      return p.string();
    };
    daemon = write("daemon.yaml", config_text(identity("", "daemon")));
    operator_ = write("operator.yaml", config_text(identity("", "operator")));
    plain = write("plain.yaml", config_text({}));
    rogue = write("rogue.yaml", config_text(identity("rogue", "intruder")));
    // Our CA named as its CA, but a certificate the rogue CA signed.
    Keys forged_keys = identity("", "operator");
    forged_keys[2].second = "rogue/intruder_cert.pem";
    forged_keys[3].second = "rogue/intruder_key.pem";
    forged = write("forged.yaml", config_text(forged_keys));
  }
};

std::string valvectl(const std::string& config, double timeout_s) {
  return std::string(VALVED_BINARY_DIR) + "/bin/valvectl --config " + config + " --timeout " +
         std::to_string(timeout_s) + " ";
}

struct ProbeResult {
  int exit_code = -1;
  long status = -1, acks = -1, written = -1;
  std::string output;
};

// dds_probe in its own process: what it read and what it wrote blindly over duration_s.
ProbeResult probe(const std::string& config, double duration_s, const std::string& robot = kRobot) {
  const ProcessResult r = run(std::string(VALVED_BINARY_DIR) + "/tests/dds_probe --config " + config +
                              " --robot " + robot + " --duration " + std::to_string(duration_s));
  ProbeResult p;
  p.exit_code = r.exit_code;
  p.output = r.output;
  const auto at = r.output.find("status ");
  if (at != std::string::npos) {
    std::sscanf(r.output.c_str() + at, "status %ld acks %ld written %ld", &p.status, &p.acks, &p.written);
  }
  return p;
}

class SecuredDaemon : public ::testing::Test {
 protected:
  void SetUp() override {
    const Pki& pki = Pki::get();
    ASSERT_TRUE(pki.error.empty()) << "DDS Security test cannot run: " << pki.error;
    valved::DdsEndpointOptions o;
    o.dds = valved::load_config(pki.daemon).dds;
    ASSERT_TRUE(o.dds.security.enabled);
    o.rules.valves = {"P1/V1", "P1/V2"};
    endpoint = std::make_unique<valved::DdsEndpoint>(std::move(o));
    core = std::make_unique<testing_support::StandInCore>(*endpoint, 0.15);
  }
  void TearDown() override {
    core.reset();
    endpoint.reset();
  }

  // The operator reads status now: the daemon is up and discoverable while the others fail.
  void expect_operator_sees_daemon() {
    const ProcessResult r = run(valvectl(Pki::get().operator_, 30) + "status");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ASSERT_NE(r.output.find(kRobot), std::string::npos) << r.output;
  }

  // A participant with config can neither read status nor send commands, through valvectl or
  // by writing commands without waiting for a match; the endpoint took nothing from it.
  void expect_shut_out(const std::string& config) {
    auto status = std::async(std::launch::async, [&] { return run(valvectl(config, 8) + "status --json"); });
    auto stop = std::async(std::launch::async, [&] { return run(valvectl(config, 8) + "stop"); });
    auto blind = std::async(std::launch::async, [&] { return probe(config, 8.0); });
    const ProcessResult s = status.get();
    EXPECT_EQ(s.exit_code, 2) << s.output;
    EXPECT_NE(s.output.find("no status from robot '" + std::string(kRobot) + "'"), std::string::npos)
        << s.output;
    EXPECT_EQ(s.output.find("\"robot_id\""), std::string::npos) << "status leaked:\n" << s.output;
    const ProcessResult c = stop.get();
    EXPECT_EQ(c.exit_code, 2) << c.output;
    const ProbeResult p = blind.get();
    EXPECT_EQ(p.exit_code, 0) << p.output;
    EXPECT_GT(p.written, 50) << p.output;
    EXPECT_EQ(p.status, 0) << p.output;
    EXPECT_EQ(p.acks, 0) << p.output;
    EXPECT_EQ(endpoint->stats().commands_accepted, 0u);
    EXPECT_EQ(endpoint->stats().commands_rejected, 0u);
    EXPECT_TRUE(core->received().empty()) << "a command from an unauthenticated participant got in";
    EXPECT_EQ(core->state(), "Idle");
  }

  std::unique_ptr<valved::DdsEndpoint> endpoint;
  std::unique_ptr<testing_support::StandInCore> core;
};

TEST_F(SecuredDaemon, CredentialedOperatorReadsStatusAndSendsCommands) {
  const std::string& op = Pki::get().operator_;
  const ProcessResult status = run(valvectl(op, 30) + "status --json");
  ASSERT_EQ(status.exit_code, 0) << status.output;
  EXPECT_NE(status.output.find("{\"robot_id\":\"secure-baxter\""), std::string::npos) << status.output;

  const ProcessResult pause = run(valvectl(op, 30) + "pause");
  EXPECT_EQ(pause.exit_code, 3) << pause.output;
  EXPECT_NE(pause.output.find("cannot pause in state Idle"), std::string::npos) << pause.output;
  const ProcessResult target = run(valvectl(op, 30) + "target P1/V2:ccw:90");
  EXPECT_EQ(target.exit_code, 0) << target.output;
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (core->received().empty() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(10ms);
  const auto received = core->received();
  ASSERT_EQ(received.size(), 1u);
  EXPECT_EQ(received[0].kind, valved::CommandKind::kTarget);
  EXPECT_EQ(received[0].targets[0].valve.view(), "P1/V2");

  // The probe that finds nothing in the other tests finds the daemon with this identity.
  const ProbeResult p = probe(op, 8.0);
  EXPECT_EQ(p.exit_code, 0) << p.output;
  EXPECT_GT(p.status, 0) << p.output;
  EXPECT_GT(p.acks, 0) << p.output;
  EXPECT_GT(endpoint->stats().commands_accepted, 1u);
}

TEST_F(SecuredDaemon, UnsecuredParticipantCanNeitherReadStatusNorCommand) {
  expect_operator_sees_daemon();
  expect_shut_out(Pki::get().plain);
}

TEST_F(SecuredDaemon, IdentityFromAnotherCaCanNeitherReadStatusNorCommand) {
  expect_operator_sees_daemon();
  // The rogue PKI is complete and self-consistent: the intruder joins the domain, but the
  // daemon's handshake rejects a certificate its identity CA did not sign.
  expect_shut_out(Pki::get().rogue);
}

TEST_F(SecuredDaemon, CertificateItsNamedCaDidNotSignCannotJoin) {
  const ProcessResult r = run(valvectl(Pki::get().forged, 5) + "status");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("DDS Security"), std::string::npos) << r.output;
  const ProbeResult p = probe(Pki::get().forged, 1.0);
  EXPECT_EQ(p.exit_code, 2) << p.output;
  EXPECT_EQ(p.written, -1) << p.output;  // never got as far as a writer
  EXPECT_TRUE(core->received().empty());
}

// The control for the shut-out tests: without security on either side the same probe reads
// the daemon and its commands arrive, so "nothing got through" above is security's doing.
TEST(DdsSecurityControl, UnsecuredProbeReadsAnUnsecuredDaemon) {
  const Pki& pki = Pki::get();
  ASSERT_TRUE(pki.error.empty()) << "DDS Security test cannot run: " << pki.error;
  valved::DdsEndpointOptions o;
  o.dds = valved::load_config(pki.plain).dds;
  o.dds.robot_id = "plain-baxter";
  valved::DdsEndpoint endpoint(std::move(o));
  testing_support::StandInCore core(endpoint, 0.15);
  const ProbeResult p = probe(pki.plain, 5.0, "plain-baxter");
  EXPECT_EQ(p.exit_code, 0) << p.output;
  EXPECT_GT(p.status, 0) << p.output;
  EXPECT_GT(p.acks, 0) << p.output;
  EXPECT_GT(endpoint.stats().commands_accepted, 0u);
}

// dds.security in the configuration: file:line:key errors, paths resolved against the file.
class SecurityConfig : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(Pki::get().error.empty()) << Pki::get().error; }

  std::string write(const std::string& text) {
    path = (Pki::get().dir / "edited.yaml").string();
    std::ofstream(path) << text;
    return path;
  }

  void expect_error(const Keys& keys, const std::string& key, const std::string& what) {
    const std::string text = config_text(keys);
    write(text);
    try {
      (void)valved::load_config(path);
      FAIL() << "expected a ConfigError for " << key;
    } catch (const valved::ConfigError& e) {
      const std::string msg = e.what();
      const std::string leaf = key.substr(key.rfind('.') + 1);
      int line = line_of(text, "    " + leaf + ":");
      if (line == 0) line = line_of(text, "  security:");
      EXPECT_EQ(e.key(), key) << msg;
      EXPECT_EQ(e.line(), line) << msg;
      EXPECT_EQ(msg.rfind(path + ":" + std::to_string(line) + ": " + key + ": ", 0), 0u) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
    }
  }

  std::string path;
};

TEST_F(SecurityConfig, ResolvesEveryDocumentAndPrintsThem) {
  const valved::Config c = valved::load_config(Pki::get().operator_);
  const auto& s = c.dds.security;
  EXPECT_TRUE(s.enabled);
  EXPECT_EQ(s.identity_ca, (Pki::get().dir / "identity_ca.pem").string());
  EXPECT_EQ(s.identity_certificate, (Pki::get().dir / "operator_cert.pem").string());
  EXPECT_EQ(s.permissions, (Pki::get().dir / "permissions.p7s").string());
  EXPECT_TRUE(s.plugin_dir.empty());
  // The effective configuration loads again to the same values.
  const std::string yaml = valved::to_yaml(c);
  EXPECT_NE(yaml.find("  security:\n    enabled: true\n    identity_ca: " + s.identity_ca), std::string::npos)
      << yaml;
  const valved::Config again = valved::load_config(write(yaml));
  EXPECT_EQ(again.dds.security.governance, s.governance);
  EXPECT_EQ(again.dds.security.private_key, s.private_key);
  EXPECT_TRUE(again.dds.security.enabled);
}

TEST_F(SecurityConfig, DisabledNeedsNoDocuments) {
  const valved::Config none = valved::load_config(Pki::get().plain);
  EXPECT_FALSE(none.dds.security.enabled);
  Keys keys = identity("", "operator", false);
  keys[5].second = "not-yet-deployed/governance.p7s";
  const valved::Config named = valved::load_config(write(config_text(keys)));
  EXPECT_FALSE(named.dds.security.enabled);
  EXPECT_EQ(named.dds.security.governance, (Pki::get().dir / "not-yet-deployed/governance.p7s").string());
  // And a participant from it is not secured.
  EXPECT_FALSE(valved::DdsParticipant(named.dds).secured());
}

TEST_F(SecurityConfig, MissingFileIsNamedWithItsLine) {
  Keys keys = identity("", "operator");
  keys[5].second = "nowhere/governance.p7s";
  expect_error(keys, "dds.security.governance", "no such file: " + (Pki::get().dir / "nowhere").string());
}

TEST_F(SecurityConfig, EnabledRequiresEveryDocument) {
  Keys keys = identity("", "operator");
  keys.erase(keys.begin() + 6);  // permissions
  expect_error(keys, "dds.security.permissions", "missing required key");
}

TEST_F(SecurityConfig, UnsignedGovernanceAndWrongPemAreRefused) {
  Keys keys = identity("", "operator");
  keys[5].second = "governance.xml";  // the document before `openssl smime -sign`
  expect_error(keys, "dds.security.governance", "is not a signed S/MIME document");
  keys = identity("", "operator");
  keys[3].second = "operator_cert.pem";
  expect_error(keys, "dds.security.private_key", "is not a PEM private key");
}

TEST_F(SecurityConfig, UnknownKeyAndBadPluginDir) {
  Keys keys = identity("", "operator");
  keys.emplace_back("crl", "crl.pem");
  expect_error(keys, "dds.security.crl", "unknown key");
  keys = identity("", "operator");
  keys.emplace_back("plugin_dir", "no-plugins-here");
  expect_error(keys, "dds.security.plugin_dir", "no such directory");
}

TEST_F(SecurityConfig, PluginDirWithoutPluginsFailsAtJoin) {
  Keys keys = identity("", "operator");
  keys.emplace_back("plugin_dir", "rogue");  // a directory, but no libdds_security_*.so in it
  const valved::Config c = valved::load_config(write(config_text(keys)));
  try {
    valved::DdsParticipant p(c.dds);
    FAIL() << "a participant joined without the security plugins";
  } catch (const valved::DdsSecurityError& e) {
    EXPECT_NE(std::string(e.what()).find("security plugins"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find((Pki::get().dir / "rogue").string()), std::string::npos) << e.what();
  }
}

}  // namespace
