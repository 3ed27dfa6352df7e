// Cameras over DDS: capture stamp -> the result in the control core, per camera, with Baxter's
// two streams at once (head and left hand, 1280x800 at 20 fps, the simulator's rendered frames).
// The robot's side (SimBackend cameras behind ImageServers) runs in a forked process, as
// valve-simbot does; this process reads them through DdsCamera, runs each camera's CameraPipeline
// as the daemon's vision threads do and hands the result through an rt::LatestValue to a thread
// ticking at the control period, which records capture -> the first tick that sees it (what the
// daemon's status vision[] reports). The baseline, in the same run: the same on the simulator's
// cameras in this process (the daemon with backend sim).
//   bench_dds_camera [--json=FILE] [--mode=full|quick]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bench_report.hpp"
#include "daemon/backends/camera/dds_camera.hpp"
#include "daemon/backends/camera/image_server.hpp"
#include "daemon/backends/sim/backend_sim.hpp"
#include "daemon/config/config.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "daemon/drivers/camera_pipeline.hpp"
#include "rt/latest_value.hpp"

namespace {

constexpr const char* kLoopback = VALVED_SOURCE_DIR "/etc/cyclonedds-loopback.xml";
constexpr std::array<fsm::CameraId, 2> kStreams{fsm::CameraId::kHead, fsm::CameraId::kLeftHand};
constexpr std::array<const char*, 2> kNames{"head", "left_hand"};

valved::Config bench_config() {
  valved::Config c = valved::load_config(VALVED_SOURCE_DIR "/etc/valved.yaml");
  const std::string tag = "rt/bench_" + std::to_string(::getpid()) + "/";
  c.cameras.head.topic = tag + "head_camera/image";
  c.cameras.left_hand.topic = tag + "left_hand_camera/image";
  c.cameras.right_hand.topic = tag + "right_hand_camera/image";
  c.cameras.request_topic = tag + "camera_request";
  return c;
}

const valved::CameraConfig& camera_of(const valved::Config& c, fsm::CameraId id) {
  return id == fsm::CameraId::kHead ? c.cameras.head : c.cameras.left_hand;
}

/// The robot's side: serves the simulator's head and left hand cameras until `fd` closes.
[[noreturn]] void robot_process(const valved::Config& config, int fd) {
  int rc = 0;
  try {
    const kinematics::RobotDescription robot = valved::load_robot(config);
    const sim::Scene scene = valved::load_scene(config.backend.scene, robot);
    const valved::DaemonClock clock;
    valved::SimBackend sim(config, robot, scene, 5, clock);
    sim.start();
    valved::DdsParticipant participant(config.dds);
    std::vector<std::unique_ptr<valved::ImageServer>> servers;
    for (fsm::CameraId id : kStreams) {
      servers.push_back(std::make_unique<valved::ImageServer>(
          participant, id, camera_of(config, id).topic, sim.camera(id), clock, config.cameras.request_topic));
      servers.back()->start();
    }
    char b = 0;
    while (::read(fd, &b, 1) > 0) {
    }
    for (const auto& s : servers) {
      const valved::ImageServerStats st = s->stats();
      std::printf("bench_dds_camera: served %s: %llu published, %llu write errors\n", s->topic().c_str(),
                  static_cast<unsigned long long>(st.published),
                  static_cast<unsigned long long>(st.write_errors));
    }
    std::fflush(stdout);
    servers.clear();
    sim.stop();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_dds_camera (robot side): %s\n", e.what());
    rc = 1;
  }
  std::_Exit(rc);
}

struct Latencies {
  std::vector<double> in_hand_ms;  ///< capture stamp -> frame in hand
  std::vector<double> result_ms;   ///< capture stamp -> vision result ready for the core
  std::vector<double> core_ms;     ///< capture stamp -> the first control tick that sees it
  std::uint64_t frames = 0;
};

/// Each camera on its own thread for `seconds`: grab, then the camera's pipeline, its result
/// to a tick thread at the control period.
std::array<Latencies, 2> measure(const valved::Config& config, std::array<valved::CameraBackend*, 2> cams,
                                 const valved::DaemonClock& clock, double seconds) {
  std::array<Latencies, 2> out;
  std::array<rt::LatestValue<double>, 2> results;  // capture time of the newest result
  std::atomic<bool> done{false};
  std::thread tick([&] {
    std::array<std::uint64_t, 2> used{};
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(config.control.period_s));
    auto next = std::chrono::steady_clock::now();
    while (!done.load()) {
      next += period;
      std::this_thread::sleep_until(next);
      const double now = clock.now();
      for (std::size_t k = 0; k < 2; ++k) {
        std::uint64_t seq = 0;
        const double t = results[k].peek(&seq);
        if (seq != 0 && seq != used[k]) out[k].core_ms.push_back(1e3 * (now - t));
        used[k] = seq;
      }
    }
  });
  std::array<std::thread, 2> threads;
  for (std::size_t k = 0; k < 2; ++k) {
    threads[k] = std::thread([&, k] {
      valved::CameraPipeline pipe(camera_of(config, kStreams[k]), config.vision, config.procedure, k == 0);
      cv::Mat frame;
      std::uint64_t seq = 0;
      const double end = clock.now() + seconds;
      while (clock.now() < end) {
        double t = 0.0;
        if (!cams[k]->grab(frame, t)) continue;
        const double in_hand = clock.now();
        (void)pipe.process(frame, t, ++seq);
        const double result = clock.now();
        if (seq <= 5) continue;  // discovery and first-frame allocations
        results[k].write(t);
        out[k].in_hand_ms.push_back(1e3 * (in_hand - t));
        out[k].result_ms.push_back(1e3 * (result - t));
        ++out[k].frames;
      }
    });
  }
  for (auto& t : threads) t.join();
  done.store(true);
  tick.join();
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Options options = bench::parse_options(argc, argv);
  ::setenv("CYCLONEDDS_URI", (std::string("file://") + kLoopback).c_str(), 0);
  const double seconds = options.quick ? 6.0 : 20.0;
  const valved::Config config = bench_config();

  int fds[2];
  if (::pipe(fds) != 0) return 1;
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(fds[1]);
    robot_process(config, fds[0]);
  }
  ::close(fds[0]);

  bench::Report report;
  int rc = 0;
  try {
    const valved::DaemonClock clock;
    std::array<Latencies, 2> dds;
    std::uint64_t rejected = 0;
    {
      valved::DdsCameras cameras(config, clock);
      std::array<std::unique_ptr<valved::CameraBackend>, 2> cams{cameras.camera(kStreams[0]),
                                                                 cameras.camera(kStreams[1])};
      for (auto& c : cams) c->set_wanted(true);
      dds = measure(config, {cams[0].get(), cams[1].get()}, clock, seconds);
      for (auto& c : cams) {
        rejected += static_cast<const valved::DdsCamera&>(*c).rejects().total();
        std::printf("bench_dds_camera: %s: %s\n", c->describe().c_str(), c->counters().c_str());
      }
    }
    ::close(fds[1]);
    int status = 0;
    ::waitpid(child, &status, 0);

    // The baseline: the same pipelines on the simulator's cameras in this process.
    std::array<Latencies, 2> local;
    {
      const kinematics::RobotDescription robot = valved::load_robot(config);
      const sim::Scene scene = valved::load_scene(config.backend.scene, robot);
      valved::SimBackend sim(config, robot, scene, 5, clock);
      sim.start();
      std::array<std::unique_ptr<valved::CameraBackend>, 2> cams{sim.camera(kStreams[0]),
                                                                 sim.camera(kStreams[1])};
      local = measure(config, {cams[0].get(), cams[1].get()}, clock, seconds);
      sim.stop();
    }

    double worst_p99 = 0.0, worst_local_p99 = 0.0, worst_in_hand = 0.0, fps = 0.0, local_fps = 0.0;
    double worst_result = 0.0, worst_local_result = 0.0;
    for (std::size_t k = 0; k < 2; ++k) {
      const std::string name = kNames[k];
      if (dds[k].core_ms.empty() || local[k].core_ms.empty()) {
        std::fprintf(stderr, "bench_dds_camera: %s: no frames (dds %llu, local %llu)\n", name.c_str(),
                     static_cast<unsigned long long>(dds[k].frames),
                     static_cast<unsigned long long>(local[k].frames));
        rc = 1;
        continue;
      }
      const double p99 = bench::percentile(dds[k].core_ms, 0.99);
      const double local_p99 = bench::percentile(local[k].core_ms, 0.99);
      const double in_hand_p99 = bench::percentile(dds[k].in_hand_ms, 0.99);
      report.set("dds.image_latency_" + name + "_p50_ms", bench::percentile(dds[k].core_ms, 0.5));
      report.set("dds.image_latency_" + name + "_p99_ms", p99);
      report.set("dds.image_latency_" + name + "_max_ms",
                 *std::max_element(dds[k].core_ms.begin(), dds[k].core_ms.end()));
      report.set("dds.image_result_" + name + "_p99_ms", bench::percentile(dds[k].result_ms, 0.99));
      report.set("dds.image_in_hand_" + name + "_p99_ms", in_hand_p99);
      report.set("dds.image_latency_inproc_" + name + "_p99_ms", local_p99);
      report.set("dds.image_result_inproc_" + name + "_p99_ms", bench::percentile(local[k].result_ms, 0.99));
      worst_p99 = std::max(worst_p99, p99);
      worst_local_p99 = std::max(worst_local_p99, local_p99);
      worst_in_hand = std::max(worst_in_hand, in_hand_p99);
      worst_result = std::max(worst_result, bench::percentile(dds[k].result_ms, 0.99));
      worst_local_result = std::max(worst_local_result, bench::percentile(local[k].result_ms, 0.99));
      fps += static_cast<double>(dds[k].frames) / seconds / 2.0;
      local_fps += static_cast<double>(local[k].frames) / seconds / 2.0;
    }
    report.set("dds.image_latency_p99_ms", worst_p99);
    report.set("dds.image_in_hand_p99_ms", worst_in_hand);
    report.set("dds.image_latency_inproc_p99_ms", worst_local_p99);
    report.set("dds.image_result_p99_ms", worst_result);
    report.set("dds.image_result_inproc_p99_ms", worst_local_result);
    // What DDS adds, up to the result: the tick's wait on top depends on the phase between the
    // frames and the ticks (both 20 Hz), which differs from run to run, not on the transport.
    report.set("dds.image_extra_p99_ms", worst_result - worst_local_result);
    report.set("dds.image_fps", fps);  // frames a camera gets a second over DDS (20 served)
    report.set("dds.image_inproc_fps", local_fps);
    report.set("dds.image_rejected", static_cast<double>(rejected));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_dds_camera: %s\n", e.what());
    ::kill(child, SIGTERM);
    rc = 1;
  }
  if (!report.finish(options)) rc = 1;
  return rc;
}
