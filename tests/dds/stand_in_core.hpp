#pragma once
// A stand-in for the control core in the DDS tests: it drains DdsEndpoint's command queue and
// walks the six steps of sec. 4 on a timer, offering a snapshot every tick and an event per
// transition, exactly through the calls the real control thread makes. It is the other side
// of the interface, not a replacement for the endpoint (which is the real one under test).

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "daemon/dds/dds_endpoint.hpp"

namespace testing_support {

class StandInCore {
 public:
  static constexpr const char* kSteps[] = {"HeadSearch",           "ArmSearch",
                                           "ZoomCentralization",   "PoseEstimation",
                                           "AlignmentCorrections", "ApproximationManipulation"};

  StandInCore(valved::DdsEndpoint& endpoint, double step_s, double tick_s = 0.005)
      : endpoint_(endpoint), step_s_(step_s), tick_s_(tick_s) {
    snapshot_.state.assign("Idle");
    snapshot_.reason.assign("started");
    snapshot_.simulator = true;
    thread_ = std::thread([this] { run(); });
  }
  ~StandInCore() {
    running_ = false;
    thread_.join();
  }

  /// Commands the core received, in order.
  std::vector<valved::Command> received() {
    std::lock_guard l(mutex_);
    return received_;
  }
  std::string state() {
    std::lock_guard l(mutex_);
    return std::string(snapshot_.state.view());
  }

 private:
  void go(const char* to, const char* reason) {
    valved::Event e;
    e.kind = valved::EventKind::kTransition;
    e.from_state = snapshot_.state;
    e.to_state.assign(to);
    e.reason.assign(reason);
    e.valve = snapshot_.target.valve;
    e.e_p_m = snapshot_.e_p_m;
    e.e_o_rad = snapshot_.e_o_rad;
    endpoint_.push_event(e);
    snapshot_.previous_state = snapshot_.state;
    snapshot_.state.assign(to);
    snapshot_.reason.assign(reason);
    in_state_s_ = 0;
  }

  void finish(valved::Outcome outcome, const char* reason) {
    valved::Event e;
    e.kind = valved::EventKind::kValveFinished;
    e.valve = snapshot_.target.valve;
    e.outcome = outcome;
    e.reason.assign(reason);
    endpoint_.push_event(e);
    snapshot_.has_target = false;
    go("Idle", reason);
  }

  void apply(const valved::Command& c) {
    using K = valved::CommandKind;
    switch (c.kind) {
      case K::kTarget:
        snapshot_.target = c.targets[0];
        snapshot_.has_target = true;
        snapshot_.pending_count = static_cast<std::uint8_t>(c.target_count - 1);
        for (std::size_t i = 1; i < c.target_count; ++i) snapshot_.pending[i - 1] = c.targets[i];
        if (snapshot_.state == "Idle") {
          step_ = 0;
          go(kSteps[0], "target received");
        }
        break;
      case K::kPause:
        paused_from_ = std::string(snapshot_.state.view());
        go("Paused", "operator pause");
        break;
      case K::kResume:
        go(paused_from_.c_str(), "operator resume");
        break;
      case K::kAbort:
        go("Aborting", "operator abort");
        break;
      case K::kStop:
        snapshot_.has_target = false;
        if (!(snapshot_.state == "Idle")) go("Idle", "operator stop");
        break;
      case K::kLight:
      case K::kDarken:
        break;
    }
  }

  void run() {
    auto next = std::chrono::steady_clock::now();
    while (running_) {
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(tick_s_));
      std::this_thread::sleep_until(next);
      std::lock_guard l(mutex_);
      valved::Command c;
      while (endpoint_.pop_command(c)) {
        received_.push_back(c);
        apply(c);
      }
      in_state_s_ += tick_s_;
      const std::string s(snapshot_.state.view());
      if (s == "Aborting" && in_state_s_ >= step_s_) {
        finish(valved::Outcome::kAborted, "aborted by operator");
      } else if (s == kSteps[step_] && in_state_s_ >= step_s_) {
        if (step_ + 1 < 6) {
          ++step_;
          go(kSteps[step_], "step done");
        } else {
          finish(valved::Outcome::kSuccess, "valve turned");
        }
      }
      ++cycles_;
      snapshot_.stamp_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count();
      snapshot_.state_elapsed_s = in_state_s_;
      snapshot_.timing.cycles = cycles_;
      snapshot_.e_p_m = 0.001 * static_cast<double>(step_);
      for (std::size_t j = 0; j < 7; ++j) {
        snapshot_.left.position_rad[j] =
            0.1 * static_cast<double>(j) + 1e-4 * static_cast<double>(cycles_ % 100);
        snapshot_.right.position_rad[j] = -0.1 * static_cast<double>(j);
      }
      endpoint_.offer_status(snapshot_);
    }
  }

  valved::DdsEndpoint& endpoint_;
  const double step_s_;
  const double tick_s_;
  std::mutex mutex_;  // test-side observation only; the real control thread has none
  valved::StatusSnapshot snapshot_;
  std::vector<valved::Command> received_;
  std::string paused_from_;
  double in_state_s_ = 0;
  std::size_t step_ = 0;
  std::uint64_t cycles_ = 0;
  std::atomic<bool> running_{true};
  std::thread thread_;
};

}  // namespace testing_support
