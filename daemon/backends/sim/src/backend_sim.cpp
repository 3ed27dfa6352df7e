#include "daemon/backends/sim/backend_sim.hpp"

#include <chrono>

#include "daemon/backends/sim/sim_mapping.hpp"
#include "sim/camera_renderer.hpp"
#include "sim/render_scene.hpp"

namespace valved {

namespace {

// The sim thread's step in wall time: fine enough that a reading is never older than a few ms
// (the control core faults beyond robot_state_timeout_s), coarse enough to cost little.
constexpr auto kSimStep = std::chrono::milliseconds(1);

}  // namespace

/// A camera of the world: paces itself at the camera's fps in daemon time, copies the render
/// scene and the true camera pose under the world's lock, and draws outside it.
class SimBackend::Camera final : public CameraBackend {
 public:
  Camera(SimBackend& backend, fsm::CameraId id)
      : backend_(backend),
        id_(id),
        renderer_(backend.cameras_[static_cast<int>(id)]),
        period_s_(1.0 / backend.cameras_[static_cast<int>(id)].fps) {}

  bool grab(cv::Mat& out, double& capture_t) override {
    const DaemonClock& clock = backend_.clock_;
    const double now = clock.now();
    if (next_t_ < now - period_s_) next_t_ = now;  // skipped frames are not rendered late
    // Sleep in slices so close() is honoured within a few milliseconds.
    while (!closed_.load(std::memory_order_acquire)) {
      const std::int64_t left_ns = clock.monotonic_at(next_t_) - DaemonClock::monotonic_ns();
      if (left_ns <= 0) break;
      std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<std::int64_t>(left_ns, 10'000'000)));
    }
    if (closed_.load(std::memory_order_acquire)) return false;
    next_t_ += period_s_;
    std::uint64_t seed = 0;
    Eigen::Isometry3d T_base_cam;
    {
      std::lock_guard lock(backend_.mutex_);
      scene_ = backend_.world_->render_scene();  // assignment reuses the vectors' capacity
      T_base_cam = backend_.world_->true_camera(static_cast<sim::CameraId>(id_));
      capture_t = backend_.world_->time();
      seed = backend_.seed_ ^ (0xA24BAED4963EE407ULL * (++backend_.frame_counter_)) ^
             static_cast<std::uint64_t>(id_);
    }
    renderer_.render(scene_, T_base_cam, seed, out);
    return true;
  }
  void close() noexcept override { closed_.store(true, std::memory_order_release); }
  std::string describe() const override {
    return std::string("sim ") + sim::to_string(static_cast<sim::CameraId>(id_));
  }

 private:
  SimBackend& backend_;
  fsm::CameraId id_;
  sim::CameraRenderer renderer_;
  sim::RenderScene scene_;
  double period_s_;
  double next_t_ = 0.0;
  std::atomic<bool> closed_{false};
};

SimBackend::SimBackend(const Config& config, const kinematics::RobotDescription& nominal,
                       const sim::Scene& scene, std::uint64_t seed, const DaemonClock& clock)
    : clock_(clock),
      scene_(scene),
      cameras_{config.cameras.head, config.cameras.left_hand, config.cameras.right_hand},
      world_(std::make_unique<sim::World>(nominal, scene, seed, config.cameras.models())),
      seed_(seed) {}

SimBackend::~SimBackend() {
  stop();
}

void SimBackend::start() {
  if (thread_.joinable()) return;
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
}

void SimBackend::stop() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  std::lock_guard lock(mutex_);
  world_->set_arm_velocity(kinematics::Side::kLeft, kinematics::JointVector::Zero());
  world_->set_arm_velocity(kinematics::Side::kRight, kinematics::JointVector::Zero());
  world_->set_head_velocity(0.0);
}

bool SimBackend::read(RobotSample& out) noexcept {
  std::uint64_t seq = 0;
  const rt::NothrowCopy<RobotSample>& b = readings_.peek(&seq);
  if (seq == 0) return false;
  out = b.value;
  return true;
}

void SimBackend::command(const RobotCommandSample& command) noexcept {
  commands_.write(command);
}

bool SimBackend::poll_operator(fsm::Command& out) noexcept {
  return operator_.try_pop(out);
}

bool SimBackend::set_valve_lit(int flat_valve, bool lit) noexcept {
  return lit_requests_.try_push(LitRequest{flat_valve, lit});
}

std::unique_ptr<CameraBackend> SimBackend::camera(fsm::CameraId id) {
  return std::make_unique<Camera>(*this, id);
}

ScheduleProgress SimBackend::schedule_progress() const {
  std::lock_guard lock(mutex_);
  ScheduleProgress p = finished_rounds_;
  p.rounds = world_->schedule_rounds();
  for (const sim::CommandStatus& c : world_->commands()) {
    ++p.total;
    p.done += c.done ? 1 : 0;
    p.timed_out += c.timed_out ? 1 : 0;
    p.lit += c.lit || c.done || c.timed_out ? 1 : 0;
  }
  p.collisions = world_->collision_count();
  p.arms_at_rest = true;
  for (const kinematics::Side s : {kinematics::Side::kLeft, kinematics::Side::kRight})
    p.arms_at_rest = p.arms_at_rest && world_->true_arm_velocity(s).cwiseAbs().maxCoeff() < p.kRestSpeed;
  return p;
}

RobotCommandSample SimBackend::last_applied(std::uint64_t* count) const {
  std::lock_guard lock(mutex_);
  if (count != nullptr) *count = applied_count_;
  return applied_;
}

void SimBackend::run() noexcept {
  std::uint64_t last_command = 0;
  RobotCommandSample cmd;
  RobotSample sample;
  sample.valid = true;
  auto next = std::chrono::steady_clock::now();
  while (!stop_.load(std::memory_order_acquire)) {
    const double target = clock_.now();
    {
      std::lock_guard lock(mutex_);
      // Only a new command is applied: when the control thread falls silent the world's own
      // command timeout stops the arm, as Baxter's velocity mode does.
      std::uint64_t seq = 0;
      cmd = commands_.peek(&seq).value;
      if (seq != last_command && seq != 0) {
        last_command = seq;
        world_->set_arm_velocity(kinematics::Side::kLeft, cmd.qdot[0]);
        world_->set_arm_velocity(kinematics::Side::kRight, cmd.qdot[1]);
        world_->set_head_velocity(cmd.head_velocity);
        applied_ = cmd;
        ++applied_count_;
      }
      LitRequest lr;
      while (lit_requests_.try_pop(lr)) {
        if (lr.valve >= 0 && lr.valve < world_->valve_count()) world_->set_valve_lit(lr.valve, lr.lit);
      }
      const double dt = target - world_->time();
      if (dt > 0.0) world_->step(dt);
      const sim::ArmReading l = world_->read_arm(kinematics::Side::kLeft);
      const sim::ArmReading r = world_->read_arm(kinematics::Side::kRight);
      const sim::HeadReading h = world_->read_head();
      sample.stamp_t = world_->time();
      sample.q = {l.position, r.position};
      sample.qdot = {l.velocity, r.velocity};
      sample.head_pan = h.pan;
      sim::OperatorEvent ev;
      while (world_->poll_event(ev)) {
        if (ev.kind != sim::OperatorEvent::Kind::kLit) continue;
        fsm::Command c = lit_command(scene_, ev);
        c.id = ++next_command_id_;
        (void)operator_.try_push(c);  // 64 pending operator commands: a schedule never gets there
      }
      // Every event of the round was forwarded above, so the world restarts with none unread.
      if (loop_schedule_ && world_->schedule_over()) {
        for (const sim::CommandStatus& s : world_->commands()) {
          ++finished_rounds_.total;
          finished_rounds_.done += s.done ? 1 : 0;
          finished_rounds_.timed_out += s.timed_out ? 1 : 0;
          ++finished_rounds_.lit;
        }
        (void)world_->restart_schedule();
      }
    }
    readings_.write(rt::NothrowCopy<RobotSample>(sample));
    next += kSimStep;
    std::this_thread::sleep_until(next);
    if (std::chrono::steady_clock::now() - next > std::chrono::milliseconds(100))
      next = std::chrono::steady_clock::now();
  }
}

}  // namespace valved
