#pragma once
// Shared set-up of the daemon tests: the real config, robot and scene from etc/, a simulator
// backend, and camera wrappers that stall, die or deliver garbage on demand.

#include <atomic>
#include <chrono>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>

#include "daemon/backends/sim/backend_sim.hpp"
#include "daemon/backends/sim/sim_mapping.hpp"
#include "daemon/config/config.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "daemon/drivers/daemon_runtime.hpp"

namespace testing_support {

inline valved::Config daemon_config() {
  return valved::load_config(VALVED_SOURCE_DIR "/etc/valved.yaml");
}

/// What a wrapped camera does with its frames.
enum class CameraFault { kNone, kStall, kThrow, kGarbage };

/// A camera that passes frames through until told to fail.
class FaultyCamera final : public valved::CameraBackend {
 public:
  explicit FaultyCamera(std::unique_ptr<valved::CameraBackend> inner, std::atomic<int>& fault,
                        std::uint64_t seed = 7)
      : inner_(std::move(inner)), fault_(fault), rng_(seed) {}

  bool grab(cv::Mat& out, double& t) override {
    switch (static_cast<CameraFault>(fault_.load())) {
      case CameraFault::kNone:
        return inner_->grab(out, t);
      case CameraFault::kStall:
        while (!closed_.load() && static_cast<CameraFault>(fault_.load()) == CameraFault::kStall)
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
        return false;
      case CameraFault::kThrow:
        throw std::runtime_error("camera driver crashed");
      case CameraFault::kGarbage: {
        const bool ok = inner_->grab(out, t);
        switch (rng_() % 4) {
          case 0:
            out.release();  // empty
            break;
          case 1:
            out = cv::Mat(17, 23, CV_8UC3, cv::Scalar(255, 255, 255));  // wrong size
            break;
          case 2:
            out.create(800, 1280, CV_8UC3);  // the last garbage may have been empty or wrongly sized
            cv::randu(out, 0, 255);          // noise of the right size
            break;
          default:
            out = cv::Mat(800, 1280, CV_16UC1, cv::Scalar(4000));  // wrong type
            break;
        }
        return ok && (rng_() % 5 != 0);
      }
    }
    return false;
  }
  void close() noexcept override {
    closed_.store(true);
    inner_->close();
  }
  std::string describe() const override { return "faulty " + inner_->describe(); }

 private:
  std::unique_ptr<valved::CameraBackend> inner_;
  std::atomic<int>& fault_;
  std::mt19937_64 rng_;
  std::atomic<bool> closed_{false};
};

/// The daemon on the simulator with the paper's scene (or another), cameras optionally wrapped.
struct SimDaemon {
  SimDaemon(valved::Config c, const std::string& scene_file, valved::DaemonOptions options,
            std::array<std::atomic<int>*, 3> faults = {nullptr, nullptr, nullptr})
      : config(std::move(c)),
        robot(valved::load_robot(config)),
        scene(valved::load_scene(scene_file, robot)),
        clock(config.backend.time_scale) {
    auto sim = std::make_unique<valved::SimBackend>(config, robot, scene, 1, clock);
    backend = sim.get();
    valved::DaemonBackends b;
    for (int i = 0; i < 3; ++i) {
      auto cam = sim->camera(static_cast<fsm::CameraId>(i));
      if (faults[static_cast<std::size_t>(i)] != nullptr)
        cam = std::make_unique<FaultyCamera>(std::move(cam), *faults[static_cast<std::size_t>(i)]);
      b.cameras[static_cast<std::size_t>(i)] = std::move(cam);
    }
    b.robot = std::move(sim);
    if (options.demo && !options.schedule_progress) {
      valved::SimBackend* p = backend;
      options.schedule_progress = [p] { return p->schedule_progress(); };
    }
    daemon = std::make_unique<valved::Daemon>(config, robot, valved::valve_names(scene), std::move(b), clock,
                                              std::move(options));
  }

  /// Waits up to timeout_s (wall) for pred(snapshot); true if it held.
  template <class P>
  bool wait_for(P pred, double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      if (pred(daemon->latest_status())) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  valved::Config config;
  kinematics::RobotDescription robot;
  sim::Scene scene;
  valved::DaemonClock clock;
  valved::SimBackend* backend = nullptr;
  std::unique_ptr<valved::Daemon> daemon;
};

inline bool has_fault(const valved::StatusSnapshot& s, std::string_view name) {
  for (std::size_t i = 0; i < s.fault_count; ++i)
    if (s.faults[i] == name) return true;
  return false;
}

inline double max_command(const valved::StatusSnapshot& s) {
  double m = 0.0;
  for (int j = 0; j < 7; ++j) {
    m = std::max({m, std::abs(s.left.command_rad_s[static_cast<std::size_t>(j)]),
                  std::abs(s.right.command_rad_s[static_cast<std::size_t>(j)])});
  }
  return m;
}

}  // namespace testing_support
