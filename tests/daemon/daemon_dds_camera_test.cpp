// The daemon with its cameras over DDS (cameras.*.device: dds), fed by ImageServers in this
// process that serve the simulator's own rendered frames, as valve-simbot does: the frames that
// drive the procedure come through DDS, bad ones are refused and counted, and the daemon asks only
// for the cameras its step needs.
#include <array>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include "daemon/backends/camera/dds_camera.hpp"
#include "daemon/backends/camera/image_server.hpp"
#include "daemon/backends/sim/backend_sim.hpp"
#include "daemon/backends/sim/sim_mapping.hpp"
#include "daemon/config/config.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "daemon/drivers/daemon_runtime.hpp"

namespace {

using namespace std::chrono_literals;

/// The robot's camera sending its first frames at half size (a misconfigured driver).
class ShrinkingCamera final : public valved::CameraBackend {
 public:
  ShrinkingCamera(std::unique_ptr<valved::CameraBackend> inner, int bad_frames)
      : inner_(std::move(inner)), bad_left_(bad_frames) {}
  bool grab(cv::Mat& out, double& t) override {
    if (!inner_->grab(out, t)) return false;
    if (bad_left_-- > 0) cv::resize(out, out, cv::Size(out.cols / 2, out.rows / 2));
    return true;
  }
  void close() noexcept override { inner_->close(); }
  std::string describe() const override { return "shrinking " + inner_->describe(); }

 private:
  std::unique_ptr<valved::CameraBackend> inner_;
  int bad_left_;
};

/// The paper's scene with one valve lit at once.
std::string one_valve_scene(const std::string& valve) {
  std::ifstream in(VALVED_SOURCE_DIR "/etc/scenes/paper.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text = text.substr(0, text.find("\nschedule:")) + "\nschedule:\n  - {at_s: 0, valve: " + valve +
         ", priority: 1, direction: cw, angle_deg: 90}\n";
  const std::string path =
      (std::filesystem::temp_directory_path() / ("valved-dds-camera-" + std::to_string(::getpid()) + ".yaml"))
          .string();
  std::ofstream(path) << text;
  return path;
}

TEST(DaemonDdsCameras, TheProcedureSeesThroughDdsAndAsksOnlyForTheCamerasItsStepNeeds) {
  valved::Config config = valved::load_config(VALVED_SOURCE_DIR "/etc/valved.yaml");
  config.core.robot_state_timeout_s = 0.5;  // a stall of the sim thread on 2 shared cores is not this test's
  const std::string tag = "rt/test_" + std::to_string(::getpid()) + "/";
  std::array<valved::CameraConfig*, 3> cams{&config.cameras.head, &config.cameras.left_hand,
                                            &config.cameras.right_hand};
  for (int c = 0; c < 3; ++c) {
    cams[static_cast<std::size_t>(c)]->device = "dds";
    cams[static_cast<std::size_t>(c)]->topic =
        tag + valved::baxter_camera_name(static_cast<fsm::CameraId>(c)) + "/image";
  }
  config.cameras.request_topic = tag + "camera_request";

  const kinematics::RobotDescription robot = valved::load_robot(config);
  const std::string scene_file = one_valve_scene("right/a");
  const sim::Scene scene = valved::load_scene(scene_file, robot);
  std::filesystem::remove(scene_file);
  const valved::DaemonClock clock;
  auto sim = std::make_unique<valved::SimBackend>(config, robot, scene, 1, clock);

  // The robot's side: the simulator's cameras behind ImageServers; the head's first 10 frames
  // are half size, which the daemon must refuse, count and survive.
  valved::DdsParticipant robot_side(config.dds);
  std::vector<std::unique_ptr<valved::ImageServer>> servers;
  for (int c = 0; c < 3; ++c) {
    const auto id = static_cast<fsm::CameraId>(c);
    std::unique_ptr<valved::CameraBackend> cam = sim->camera(id);
    if (c == 0) cam = std::make_unique<ShrinkingCamera>(std::move(cam), 10);
    servers.push_back(
        std::make_unique<valved::ImageServer>(robot_side, id, cams[static_cast<std::size_t>(c)]->topic,
                                              std::move(cam), clock, config.cameras.request_topic));
    servers.back()->start();
  }

  // The daemon's side, as main builds it for device dds.
  valved::DdsCameras dds_cameras(config, clock);
  valved::DaemonBackends backends;
  for (int c = 0; c < 3; ++c)
    backends.cameras[static_cast<std::size_t>(c)] = dds_cameras.camera(static_cast<fsm::CameraId>(c));
  backends.robot = std::move(sim);
  valved::DaemonOptions options;
  options.dds = false;
  options.print = false;
  auto daemon = std::make_unique<valved::Daemon>(config, robot, valved::valve_names(scene),
                                                 std::move(backends), clock, std::move(options));
  daemon->start();

  auto streaming = [&](int c) { return servers[static_cast<std::size_t>(c)]->stats().streaming; };
  int most_streaming = 0;
  // When each camera was first seen streaming (CLOCK_REALTIME, as the events are stamped): a
  // sighting comes after the stream started, so a hand seen after the head search ended may have
  // started earlier, but one seen before it surely did.
  std::array<std::int64_t, 3> first_seen_ns{};
  bool found = false;
  std::string state;
  const auto end = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < end) {
    const valved::StatusSnapshot s = daemon->latest_status();
    state = std::string(s.state.view());
    const int n = int{streaming(0)} + int{streaming(1)} + int{streaming(2)};
    most_streaming = std::max(most_streaming, n);
    for (int c = 0; c < 3; ++c) {
      if (first_seen_ns[static_cast<std::size_t>(c)] == 0 && streaming(c))
        first_seen_ns[static_cast<std::size_t>(c)] = valved::DaemonClock::realtime_ns();
    }
    // The head found the lit valve in frames that came over DDS; an arm and its camera take over.
    if (s.active_arm != valved::ActiveArm::kNone && state != "head_search" && state != "idle") {
      const int hand = s.active_arm == valved::ActiveArm::kLeft ? 1 : 2;
      // ... and the core has used a result of that camera's frames; status counts the refused.
      if (streaming(hand) && !streaming(0) && !streaming(3 - hand) &&
          s.vision[static_cast<std::size_t>(hand)].results > 0 && s.vision[0].rejected > 0) {
        found = true;
        break;
      }
    }
    std::this_thread::sleep_for(10ms);
  }
  const valved::DaemonReport r = daemon->stop();
  for (auto& s : servers) s->stop();
  std::string trace;
  std::int64_t search_end_ns = 0;  // the control tick that left the head search
  for (const valved::Event& e : daemon->events()) {
    trace += std::string(valved::to_string(e.kind)) + " " + std::string(e.from_state.view()) + " -> " +
             std::string(e.to_state.view()) + " (" + std::string(e.reason.view()) + ")\n";
    if (search_end_ns == 0 && e.kind == valved::EventKind::kTransition &&
        e.from_state.view() == "head_search")
      search_end_ns = e.stamp_ns;
  }
  EXPECT_TRUE(found) << "last state " << state << "\n" << trace;
  ASSERT_GT(search_end_ns, 0) << trace;
  // The head streamed during the head search, the hand camera only once it was over, the other
  // hand never.
  EXPECT_GT(first_seen_ns[0], 0);
  EXPECT_LT(first_seen_ns[0], search_end_ns);
  const int hand = first_seen_ns[1] != 0 ? 1 : 2;
  EXPECT_GT(first_seen_ns[static_cast<std::size_t>(hand)], search_end_ns);
  EXPECT_EQ(first_seen_ns[static_cast<std::size_t>(3 - hand)], 0);
  EXPECT_EQ(servers[static_cast<std::size_t>(3 - hand)]->stats().published, 0u);
  EXPECT_LE(most_streaming, 2);
  EXPECT_EQ(r.frames[0] > 0, true);
  EXPECT_GT(r.vision_latency[0].results, 0u);
  EXPECT_LT(r.vision_latency[0].p50_ms, 1e3 * config.core.max_measurement_age_s);
  // The half-size frames: refused by reason, counted in status and the report, and harmless.
  EXPECT_GE(r.vision_latency[0].rejected, 1u);
  EXPECT_LE(r.vision_latency[0].rejected, 10u);
  EXPECT_NE(r.camera_counters[0].find("rejected: wrong_size "), std::string::npos) << r.camera_counters[0];
  EXPECT_EQ(r.vision_latency[1].rejected + r.vision_latency[2].rejected, 0u);
  EXPECT_EQ(r.last_command.max_abs(), 0.0);
  servers.clear();
  daemon.reset();
}

}  // namespace
