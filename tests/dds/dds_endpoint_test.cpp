// The daemon's DDS endpoint with real participants on loopback: valvectl, run as a separate
// process, sends commands and reads status and events; a stand-in control core on the other
// side of the endpoint's queues walks the six steps.
#include "daemon/dds/dds_endpoint.hpp"

#include <array>
#include <chrono>
#include <cstdio>
#include <future>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "daemon/dds/dds_client.hpp"
#include "run_command.hpp"
#include "stand_in_core.hpp"

namespace {

using namespace std::chrono_literals;

using testing_support::ProcessResult;

/// The stand-in core takes commands at its own period, after the endpoint acknowledged them to
/// valvectl: wait for it (up to 3 s) rather than race it.
template <class Core>
auto received_at_least(Core& core, std::size_t n) {
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  auto r = core.received();
  while (r.size() < n && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
    r = core.received();
  }
  return r;
}
ProcessResult run(const std::string& command) {
  return testing_support::run_command(command);
}

const std::string kValvectl = std::string(VALVED_BINARY_DIR) + "/bin/valvectl --config " VALVED_SOURCE_DIR
                                                               "/etc/valved.yaml --timeout 10 ";

valved::DdsEndpointOptions options(const std::string& robot_id, double rate_hz = 50.0) {
  valved::DdsEndpointOptions o;
  o.dds.config = VALVED_SOURCE_DIR "/etc/cyclonedds-loopback.xml";
  o.dds.robot_id = robot_id;
  o.dds.status_rate_hz = rate_hz;
  o.rules.valves = {"P1/V1", "P1/V2", "P2/V1"};
  return o;
}

class EndpointTest : public ::testing::Test {
 protected:
  EndpointTest() : endpoint(options("baxter")), core(endpoint, 0.15) {}
  valved::DdsEndpoint endpoint;
  testing_support::StandInCore core;
};

TEST_F(EndpointTest, ValvectlLightTargetAndWatchShowTheSixSteps) {
  // watch runs in its own process from before the target until the robot is back in Idle.
  auto watch =
      std::async(std::launch::async, [] { return run(kValvectl + "watch --until Idle --duration 30"); });
  std::this_thread::sleep_for(1500ms);  // let watch join the domain (its events are volatile)

  const ProcessResult light = run(kValvectl + "light P1/V2");
  EXPECT_EQ(light.exit_code, 0) << light.output;
  const ProcessResult target = run(kValvectl + "target P1/V2:ccw:90");
  EXPECT_EQ(target.exit_code, 0) << target.output;
  EXPECT_NE(target.output.find("accepted"), std::string::npos) << target.output;

  const ProcessResult w = watch.get();
  EXPECT_EQ(w.exit_code, 0) << w.output;
  for (const char* step : testing_support::StandInCore::kSteps) {
    EXPECT_NE(w.output.find(std::string("-> ") + step), std::string::npos) << step << " missing in:\n"
                                                                           << w.output;
  }
  EXPECT_NE(w.output.find("valve P1/V2 success"), std::string::npos) << w.output;
  EXPECT_NE(w.output.find("-> Idle"), std::string::npos) << w.output;

  const auto received = received_at_least(core, 2);
  ASSERT_EQ(received.size(), 2u);
  EXPECT_EQ(received[0].kind, valved::CommandKind::kLight);
  EXPECT_EQ(received[1].kind, valved::CommandKind::kTarget);
  EXPECT_EQ(received[1].targets[0].valve.view(), "P1/V2");
  EXPECT_EQ(received[1].targets[0].direction, kinematics::Direction::kCounterClockwise);
  EXPECT_NEAR(received[1].targets[0].angle_rad, M_PI / 2, 1e-12);
}

TEST_F(EndpointTest, StatusJsonParses) {
  const ProcessResult r =
      run(kValvectl +
          "status --json | python3 -c 'import json,sys; d=json.load(sys.stdin); "
          "assert d[\"robot_id\"]==\"baxter\", d; assert d[\"state\"]==\"Idle\", d; "
          "assert len(d[\"left\"][\"position_rad\"])==7; print(\"parsed\", d[\"serial\"])'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("parsed"), std::string::npos) << r.output;
}

TEST_F(EndpointTest, RejectedCommandExits3WithReasonAndChangesNothing) {
  valved::DdsClient observer(options("baxter").dds);
  ASSERT_TRUE(observer.status("baxter", 10.0));
  const auto before = observer.status("baxter", 1.0);

  const ProcessResult unknown = run(kValvectl + "target P7/V7");
  EXPECT_EQ(unknown.exit_code, 3) << unknown.output;
  EXPECT_NE(unknown.output.find("unknown valve P7/V7"), std::string::npos) << unknown.output;
  const ProcessResult angle = run(kValvectl + "target P1/V1:cw:720");
  EXPECT_EQ(angle.exit_code, 3) << angle.output;
  EXPECT_NE(angle.output.find("out of range"), std::string::npos) << angle.output;
  const ProcessResult resume = run(kValvectl + "resume");
  EXPECT_EQ(resume.exit_code, 3) << resume.output;
  EXPECT_NE(resume.output.find("cannot resume in state Idle"), std::string::npos) << resume.output;

  // Each rejection is also an event.
  int rejected_events = 0;
  while (auto e = observer.next_event("baxter", 2.0)) {
    if (e->event.kind == valved::EventKind::kCommandRejected) ++rejected_events;
    if (rejected_events == 3) break;
  }
  EXPECT_EQ(rejected_events, 3);
  EXPECT_TRUE(core.received().empty()) << "a rejected command reached the control core";
  EXPECT_EQ(core.state(), "Idle");
  const auto after = observer.status("baxter", 1.0);
  ASSERT_TRUE(before && after);
  EXPECT_EQ(after->snapshot.state.view(), before->snapshot.state.view());
  EXPECT_EQ(endpoint.stats().commands_rejected, 3u);
  EXPECT_EQ(endpoint.stats().commands_accepted, 0u);
}

TEST_F(EndpointTest, BadUsageAndAbsentDaemonExit2) {
  EXPECT_EQ(run(kValvectl + "target NOSLASH").exit_code, 2);
  EXPECT_EQ(run(kValvectl + "target P1/V1:sideways").exit_code, 2);
  EXPECT_EQ(run(kValvectl + "frobnicate").exit_code, 2);
  const auto t0 = std::chrono::steady_clock::now();
  const ProcessResult ghost =
      run(std::string(VALVED_BINARY_DIR) + "/bin/valvectl --config " VALVED_SOURCE_DIR
                                           "/etc/valved.yaml --timeout 1 --robot ghost pause");
  EXPECT_EQ(ghost.exit_code, 2) << ghost.output;
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 30s);
  EXPECT_TRUE(core.received().empty());
}

TEST_F(EndpointTest, PauseResumeAbortRoundTrip) {
  valved::DdsClient client(options("baxter").dds);
  valved::Command c;
  c.id = valved::DdsClient::new_command_id();
  c.kind = valved::CommandKind::kTarget;
  c.target_count = 2;
  c.targets[0] = {valved::ValveString("P1/V1"), kinematics::Direction::kClockwise, 1.0};
  c.targets[1] = {valved::ValveString("P2/V1"), kinematics::Direction::kCounterClockwise, 2.0};
  auto reply = client.send("baxter", c, 10.0);
  ASSERT_EQ(reply.outcome, valved::CommandOutcome::kAccepted) << reply.reason;
  // Wait until the status shows the core working on it.
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  std::optional<valved::RobotStatus> st;
  do {
    std::this_thread::sleep_for(20ms);
    st = client.status("baxter", 1.0);
  } while (st && !st->snapshot.has_target && std::chrono::steady_clock::now() < deadline);
  ASSERT_TRUE(st && st->snapshot.has_target);
  EXPECT_EQ(st->snapshot.pending_count, 1);
  EXPECT_EQ(st->snapshot.pending[0].valve.view(), "P2/V1");

  const ProcessResult pause = run(kValvectl + "pause");
  EXPECT_EQ(pause.exit_code, 0) << pause.output;
  do {
    std::this_thread::sleep_for(20ms);
    st = client.status("baxter", 1.0);
  } while (st && !(st->snapshot.state == "Paused") && std::chrono::steady_clock::now() < deadline);
  ASSERT_TRUE(st);
  EXPECT_EQ(st->snapshot.state.view(), "Paused");
  EXPECT_EQ(run(kValvectl + "pause").exit_code, 3);
  EXPECT_EQ(run(kValvectl + "resume").exit_code, 0);
  EXPECT_EQ(run(kValvectl + "abort").exit_code, 0);
  EXPECT_EQ(run(kValvectl + "stop").exit_code, 0);
  const auto received = received_at_least(core, 5);
  ASSERT_EQ(received.size(), 5u);
  EXPECT_EQ(received[0].id, c.id);
  EXPECT_EQ(received[1].kind, valved::CommandKind::kPause);
  EXPECT_EQ(received[4].kind, valved::CommandKind::kStop);
}

TEST_F(EndpointTest, StatusKeepsItsConfiguredRateWhileWorking) {
  valved::DdsClient client(options("baxter").dds);
  ASSERT_TRUE(client.status("baxter", 10.0));
  valved::Command c;
  c.id = valved::DdsClient::new_command_id();
  c.kind = valved::CommandKind::kTarget;
  c.target_count = 1;
  c.targets[0] = {valved::ValveString("P1/V1"), kinematics::Direction::kClockwise, 1.0};
  ASSERT_EQ(client.send("baxter", c, 10.0).outcome, valved::CommandOutcome::kAccepted);
  // Count what arrives over 3 s while the core walks the steps (0.15 s each).
  const auto first = client.status("baxter", 1.0);
  std::uint64_t received = 0, last_serial = first->serial;
  std::int64_t last_source_ns = first->source_ns;
  const auto end = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < end) {
    const auto s = client.status("baxter", 0.1);
    if (s && s->serial != last_serial) {
      ++received;
      last_serial = s->serial;
      last_source_ns = s->source_ns;
    }
    std::this_thread::sleep_for(2ms);
  }
  const double published_hz = static_cast<double>(last_serial - first->serial) /
                              (1e-9 * static_cast<double>(last_source_ns - first->source_ns));
  std::printf("status: %.2f Hz published (configured 50), %llu received\n", published_hz,
              static_cast<unsigned long long>(received));
  EXPECT_NEAR(published_hz, 50.0, 5.0);
  // keep-last 1: a slow reader may miss some, but it must see most of them.
  EXPECT_GE(static_cast<double>(received), 0.8 * static_cast<double>(last_serial - first->serial));
}

TEST(DdsEndpoint, RobotsListsEveryDaemonOnTheDomain) {
  valved::DdsEndpoint a(options("baxter"));
  valved::DdsEndpoint b(options("baxter-2"));
  testing_support::StandInCore ca(a, 0.15), cb(b, 0.15);
  const ProcessResult r = run(kValvectl + "robots");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("baxter  Idle"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("baxter-2  Idle"), std::string::npos) << r.output;
  // --robot picks one: a command to baxter-2 reaches only baxter-2's core.
  const ProcessResult p = run(kValvectl + "--robot baxter-2 pause");
  EXPECT_EQ(p.exit_code, 3) << p.output;  // Idle cannot pause
  EXPECT_EQ(run(kValvectl + "--robot baxter-2 stop").exit_code, 0);
  EXPECT_EQ(received_at_least(cb, 1).size(), 1u);
  EXPECT_TRUE(ca.received().empty());
  EXPECT_EQ(b.stats().commands_rejected, 1u);
  EXPECT_EQ(a.stats().commands_rejected, 0u);
}

}  // namespace
