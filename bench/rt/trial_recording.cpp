#include "trial_recording.hpp"

#include <chrono>
#include <cstdio>
#include <deque>
#include <thread>

#include <opencv2/core.hpp>

#include "daemon/backends/sim/sim_mapping.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "daemon/drivers/driver_shell.hpp"
#include "kinematics/arm.hpp"
#include "kinematics/head.hpp"
#include "sim/world.hpp"

namespace bench_rt {

std::int64_t TrialRecording::first_tick_in(fsm::State s) const noexcept {
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    if (ticks[k].state == s) return static_cast<std::int64_t>(k);
  }
  return -1;
}

TrialRecording record_trial(const valved::Config& config, const kinematics::RobotDescription& robot,
                            double max_sim_s, const std::function<bool(const TrialRecording&)>& until) {
  const auto wall0 = std::chrono::steady_clock::now();
  const sim::Scene scene = valved::load_scene(config.backend.scene, robot);
  sim::World world(robot, scene, static_cast<std::uint64_t>(config.backend.seed), config.cameras.models());
  valved::DriverShell shell(config, robot);
  fsm::ControlCore& core = shell.core();
  const double dt = config.control.period_s;
  const std::array<double, 3> frame_period{1.0 / config.cameras.head.fps, 1.0 / config.cameras.left_hand.fps,
                                           1.0 / config.cameras.right_hand.fps};
  std::array<double, 3> next_frame{0.0, 0.0, 0.0};
  std::array<std::uint64_t, 3> seq{0, 0, 0};

  TrialRecording rec;
  rec.ticks.reserve(static_cast<std::size_t>(max_sim_s / dt) + 2);
  std::deque<fsm::Command> to_send;
  std::uint32_t command_id = 0;
  cv::Mat frame;
  fsm::CoreInputs in;
  fsm::CoreOutputs out;
  double t = 0.0;
  for (std::int64_t k = 0; t <= max_sim_s; ++k, t += dt) {
    // The operator's "valve lit" events become target commands, one per tick (as the daemon's).
    sim::OperatorEvent ev;
    while (world.poll_event(ev)) {
      if (ev.kind != sim::OperatorEvent::Kind::kLit) continue;
      fsm::Command c = valved::lit_command(scene, ev);
      c.id = ++command_id;
      to_send.push_back(c);
    }
    // Cameras due: render and vision here, never on the rt thread that replays their results.
    for (int c = 0; c < 3; ++c) {
      if (t + 1e-9 < next_frame[c]) continue;
      next_frame[c] += frame_period[c];
      if (!shell.camera_needed(c)) continue;
      world.render(static_cast<sim::CameraId>(c), frame);
      in.cameras[c] = shell.pipeline(c).process(frame, t, ++seq[c]);
      rec.observations[c].push_back({k, in.cameras[c]});
      ++rec.frames;
    }
    const sim::ArmReading l = world.read_arm(kinematics::Side::kLeft);
    const sim::ArmReading r = world.read_arm(kinematics::Side::kRight);
    in.t = t;
    in.robot.valid = true;
    in.robot.stamp_t = t;
    in.robot.q = {l.position, r.position};
    in.robot.head_pan = world.read_head().pan;
    in.command = {};
    if (!to_send.empty()) {
      in.command = to_send.front();
      to_send.pop_front();
      rec.commands.push_back({k, in.command});
    }
    core.tick(in, out);
    rec.ticks.push_back({t, in.robot, out.qdot, out.head_velocity, core.machine().state()});
    world.set_arm_velocity(kinematics::Side::kLeft, out.qdot[0]);
    world.set_arm_velocity(kinematics::Side::kRight, out.qdot[1]);
    world.set_head_velocity(out.head_velocity);
    world.step(dt);
    if (until(rec)) break;
  }
  rec.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return rec;
}

namespace {

// The records hold fixed-size Eigen members only (no pointers), so their bytes are their value.
template <class T>
bool write_vector(std::FILE* f, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  return std::fwrite(&n, sizeof n, 1, f) == 1 &&
         (n == 0 || std::fwrite(static_cast<const void*>(v.data()), sizeof(T), n, f) == n);
}

template <class T>
bool read_vector(std::FILE* f, std::vector<T>& v) {
  std::uint64_t n = 0;
  if (std::fread(&n, sizeof n, 1, f) != 1 || n > (1u << 24)) return false;
  v.resize(n);
  return n == 0 || std::fread(static_cast<void*>(v.data()), sizeof(T), n, f) == n;
}

constexpr std::uint64_t kRecordingMagic = 0x76616c7665647231ULL;  // "valvedr1"

}  // namespace

bool save_recording(const TrialRecording& rec, const char* path) {
  std::FILE* f = std::fopen(path, "wb");
  if (f == nullptr) return false;
  const std::uint64_t header[3] = {kRecordingMagic, sizeof(RecordedTick), sizeof(TimedObservation)};
  bool ok = std::fwrite(header, sizeof header, 1, f) == 1 && write_vector(f, rec.ticks);
  for (const auto& o : rec.observations) ok = ok && write_vector(f, o);
  ok = ok && write_vector(f, rec.commands) && std::fwrite(&rec.frames, sizeof rec.frames, 1, f) == 1 &&
       std::fwrite(&rec.wall_s, sizeof rec.wall_s, 1, f) == 1;
  return std::fclose(f) == 0 && ok;
}

bool load_recording(const char* path, TrialRecording& rec) {
  std::FILE* f = std::fopen(path, "rb");
  if (f == nullptr) return false;
  std::uint64_t header[3] = {};
  bool ok = std::fread(header, sizeof header, 1, f) == 1 && header[0] == kRecordingMagic &&
            header[1] == sizeof(RecordedTick) && header[2] == sizeof(TimedObservation) &&
            read_vector(f, rec.ticks);
  for (auto& o : rec.observations) ok = ok && read_vector(f, o);
  ok = ok && read_vector(f, rec.commands) && std::fread(&rec.frames, sizeof rec.frames, 1, f) == 1 &&
       std::fread(&rec.wall_s, sizeof rec.wall_s, 1, f) == 1;
  std::fclose(f);
  return ok;
}

CoreReplay::CoreReplay(const TrialRecording& recording, const kinematics::RobotDescription& robot,
                       const fsm::CoreParams& params, bool planner_thread)
    : rec_(recording),
      left_(robot.arm(kinematics::Side::kLeft)),
      right_(robot.arm(kinematics::Side::kRight)),
      head_(robot.head),
      planner_(planner_thread ? std::make_unique<valved::PlannerThread>(left_, right_, params) : nullptr),
      core_(left_, right_, head_, params, planner_.get()) {}

void CoreReplay::fast_forward(std::int64_t ticks) noexcept {
  for (std::int64_t k = 0; k < ticks && k < static_cast<std::int64_t>(rec_.ticks.size()); ++k) {
    feed(k, 0, false);
    // Ticks come faster than a period here: a plan is answered by the next tick, as at 20 ms.
    while (planner_ && planner_->running() && !planner_->idle()) std::this_thread::yield();
  }
  next_ = std::max<std::int64_t>(next_, ticks);
  // The phase's figures start here.
  mismatched_ = 0;
  transition_count_ = 0;
  states_visited_ = 1u << static_cast<unsigned>(core_.machine().state());
  for (auto& h : tick_time_) h.clear();
}

rt::CycleAction CoreReplay::on_cycle(const rt::CycleInfo& info) noexcept {
  // A missed period is a reading the daemon never saw: skip its recorded tick too, and let the
  // core hold the command as it does in the daemon.
  std::int64_t k = next_ + info.missed_periods;
  const auto last = static_cast<std::int64_t>(rec_.ticks.size()) - 1;
  if (k > last) {
    ++past_end_;
    k = last;
  }
  feed(k, info.missed_periods, info.overrun_fault);
  next_ = k + 1;
  return rt::CycleAction::kContinue;
}

void CoreReplay::feed(std::int64_t k, std::uint32_t missed, bool overrun_fault) noexcept {
  const RecordedTick& r = rec_.ticks[static_cast<std::size_t>(k)];
  in_.t = r.t;
  in_.robot = r.robot;
  // The newest result of each camera by now (what the daemon's latest-value boxes hold).
  for (int c = 0; c < fsm::kCameras; ++c) {
    const auto& obs = rec_.observations[c];
    std::size_t& i = camera_cursor_[c];
    while (i < obs.size() && obs[i].tick <= k) in_.cameras[c] = obs[i++].observation;
  }
  in_.command = {};
  if (command_cursor_ < rec_.commands.size() && rec_.commands[command_cursor_].tick <= k)
    in_.command = rec_.commands[command_cursor_++].command;
  in_.missed_periods = missed;
  in_.overrun_fault = overrun_fault;

  const auto from = static_cast<std::size_t>(core_.machine().state());
  const std::int64_t t0 = clock_.now_ns();
  core_.tick(in_, out_);
  tick_time_[from].record(clock_.now_ns() - t0);

  if (out_.qdot[0] != r.qdot[0] || out_.qdot[1] != r.qdot[1] || out_.head_velocity != r.head_velocity)
    ++mismatched_;
  const fsm::Transition& tr = out_.machine.transition;
  if (tr.happened) {
    if (transition_count_ < kMaxTransitions)
      transitions_[transition_count_] = {r.t, tr.from, tr.to, tr.reason};
    ++transition_count_;
  }
  states_visited_ |= 1u << static_cast<unsigned>(core_.machine().state());
}

}  // namespace bench_rt
