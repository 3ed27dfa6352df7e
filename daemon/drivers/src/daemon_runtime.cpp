#include "daemon/drivers/daemon_runtime.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include "daemon/dds/dds_endpoint.hpp"
#include "daemon/drivers/camera_pipeline.hpp"
#include "daemon/drivers/daemon_annotate.hpp"
#include "daemon/drivers/driver_shell.hpp"
#include "daemon/drivers/systemd_notify.hpp"
#include "fsm/control_core.hpp"
#include "fsm/faults.hpp"
#include "kinematics/arm.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/head.hpp"
#include "rt/latency_histogram.hpp"
#include "rt/latest_value.hpp"
#include "rt/nothrow_copy.hpp"
#include "rt/periodic_thread.hpp"
#include "rt/spsc_queue.hpp"

namespace valved {

namespace {

using namespace std::chrono_literals;

/// What the control thread hands the status thread besides snapshots.
struct LogRecord {
  Event event;
  double t = 0.0;            ///< daemon time [s]
  bool notice = false;       ///< a machine notice (not an event on DDS)
  bool job_success = false;  ///< kValveFinished
};

ActiveArm to_active(const fsm::Machine& m) noexcept {
  if (!m.has_job()) return ActiveArm::kNone;
  return m.active_arm() == kinematics::Side::kLeft ? ActiveArm::kLeft : ActiveArm::kRight;
}

void copy7(const kinematics::JointVector& v, std::array<double, 7>& out) noexcept {
  for (int j = 0; j < 7; ++j) out[static_cast<std::size_t>(j)] = v[j];
}

/// Wheel orientation from the filtered estimate: z = the normal toward the robot, x = the LED.
Eigen::Quaterniond wheel_rotation(const Eigen::Vector3d& n, const Eigen::Vector3d& led) noexcept {
  const Eigen::Vector3d z = n.normalized();
  Eigen::Vector3d x = led - led.dot(z) * z;
  if (x.norm() < 1e-9) return Eigen::Quaterniond::Identity();
  x.normalize();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return Eigen::Quaterniond(r);
}

void set_thread_nice(int nice) noexcept {
  // Per-thread niceness (Linux): the status and vision threads yield to everything else.
  (void)setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), nice);
}

}  // namespace

struct Daemon::Impl {
  Impl(const Config& c, const kinematics::RobotDescription& d, ValveNames n, DaemonBackends b,
       const DaemonClock& clk, DaemonOptions o)
      : config(c),
        names(std::move(n)),
        backends(std::move(b)),
        clock(clk),
        options(std::move(o)),
        shell(c, d, names.layout(), Planning::kThread) {
    if (!backends.robot) throw std::invalid_argument("daemon: no robot backend");
    // Before any thread of ours exists (DDS's below, vision, status, the backend's): they inherit
    // this thread's CPUs, so the control thread has rt.cpu to itself and its caches are not the
    // vision threads' between two cycles.
    if (config.rt.cpu >= 0 && config.rt.isolate) cpu_exclusion.emplace(config.rt.cpu);
    if (options.dds) {
      DdsEndpointOptions eo;
      eo.dds = config.dds;
      eo.rules.valves = names.all();
      eo.rules.max_angle_rad = config.procedure.max_turn_deg * M_PI / 180.0;
      endpoint = std::make_unique<DdsEndpoint>(std::move(eo));
    }
    if (!options.frames_dir.empty()) std::filesystem::create_directories(options.frames_dir);
    for (std::uint64_t& id : dds_ids) id = 0;
  }

  // ---- the control thread ----------------------------------------------------------------

  void log(const LogRecord& r, bool to_dds) noexcept {
    if (!log_queue.try_push(r)) dropped.fetch_add(1, std::memory_order_relaxed);
    if (to_dds && endpoint) (void)endpoint->push_event(r.event);
  }

  /// A DDS command as the core takes it; light and darken go to the backend instead.
  bool to_core(const Command& c, fsm::Command& out) noexcept {
    if (c.kind == CommandKind::kLight || c.kind == CommandKind::kDarken) {
      const auto id = names.find(c.valve.view());
      if (id) (void)backends.robot->set_valve_lit(names.flat_index(*id), c.kind == CommandKind::kLight);
    }
    return to_core_command(c, names, out);
  }

  rt::CycleAction on_cycle(const rt::CycleInfo& info) noexcept {
    const double t = clock.at(info.wake_ns);
    if (stop_control.load(std::memory_order_acquire)) {
      // Shutdown: zero velocity now, within this period; the world's lag does the ramp.
      last_command = RobotCommandSample{};
      backends.robot->command(last_command);
      return rt::CycleAction::kStop;
    }
    RobotSample reading;
    in.t = t;
    in.robot.valid = backends.robot->read(reading) && reading.valid;
    in.robot.rejected = in.robot.valid && reading.rejected;
    if (in.robot.valid) {
      in.robot.stamp_t = reading.stamp_t;
      in.robot.q = reading.q;
      in.robot.head_pan = reading.head_pan;
      if (!reading.rejected) last_reading = reading;
      robot_condition = reading.condition;
    }
    const bool robot_ready = robot_condition == RobotCondition::kReady;
    for (int c = 0; c < fsm::kCameras; ++c) {
      std::uint64_t seq = 0;
      const auto& o = observations[static_cast<std::size_t>(c)].peek(&seq);
      if (seq == 0) continue;
      const auto ci = static_cast<std::size_t>(c);
      in.cameras[ci] = o.value;
      if (seq != used_seq[ci] && o.value.frame_ok) {
        // Capture to the first tick that sees it: what a measurement's age is when it moves the arm.
        use_hist[ci].record(static_cast<std::int64_t>(1e9 * (t - o.value.capture_t)));
      }
      used_seq[ci] = seq;
    }

    // At most one command per tick: the operator on DDS first, then the backend's schedule.
    in.command = {};
    Command dds;
    std::uint64_t source_id = 0;
    const fsm::State state = core.machine().state();
    if (!robot_ready && state != fsm::State::kIdle && state != fsm::State::kPaused &&
        state != fsm::State::kFault) {
      // A robot that takes no commands (disabled, e-stopped): the job waits, paused, until the
      // operator resumes it on a ready robot.
      in.command.kind = fsm::CommandKind::kPause;
    } else if (endpoint && endpoint->pop_command(dds)) {
      if (!robot_ready && dds.kind == CommandKind::kResume) {
        reject_for_robot(dds.id, t);
      } else if (to_core(dds, in.command)) {
        source_id = dds.id;
      }
    } else if (!backends.robot->poll_operator(in.command)) {
      in.command = {};
    }
    if (in.command.kind != fsm::CommandKind::kNone) {
      in.command.id = ++next_core_command;
      dds_ids[in.command.id % dds_ids.size()] = source_id;
    }
    in.missed_periods = info.missed_periods;
    in.overrun_fault = info.overrun_fault;

    core.tick(in, out);
    last_command.qdot = out.qdot;
    last_command.head_velocity = out.head_velocity;
    if (!robot_ready) last_command = RobotCommandSample{};
    backends.robot->command(last_command);

    needed_mask.store(shell.camera_mask(), std::memory_order_relaxed);
    state_now.store(static_cast<std::uint8_t>(core.machine().state()), std::memory_order_relaxed);

    report_events(t);
    fill_snapshot(info, t);
    if (endpoint) endpoint->offer_status(snapshot);
    status_box.write(rt::NothrowCopy<StatusSnapshot>(snapshot));

    wake_hist.record(info.wake_latency_ns);
    compute_hist.record(rt::MonotonicClock{}.now_ns() - info.wake_ns);
    cycles.store(info.cycle + 1, std::memory_order_relaxed);
    if (options.hook.function != nullptr) options.hook.function(options.hook.context, info.cycle);
    return rt::CycleAction::kContinue;
  }

  void reject_for_robot(std::uint64_t command_id, double t) noexcept {
    LogRecord r;
    r.t = t;
    r.event.kind = EventKind::kCommandRejected;
    r.event.stamp_ns = DaemonClock::realtime_ns();
    r.event.command_id = command_id;
    r.event.reason.assign(fault_name(robot_condition));
    log(r, true);
  }

  void report_events(double t) noexcept {
    const fsm::Outputs& mo = out.machine;
    const fsm::Machine& m = core.machine();
    if (mo.transition.happened) {
      LogRecord r;
      r.t = t;
      r.event.kind = EventKind::kTransition;
      r.event.stamp_ns = DaemonClock::realtime_ns();
      r.event.from_state.assign(fsm::to_string(mo.transition.from));
      r.event.to_state.assign(fsm::to_string(mo.transition.to));
      r.event.reason.assign(fsm::to_string(mo.transition.reason));
      if (m.has_job()) r.event.valve.assign(names.name(m.job().valve));
      r.event.e_p_m = out.status.position_error_m;
      r.event.e_o_rad = out.status.orientation_error_rad;
      log(r, true);
      last_transition = mo.transition;
    }
    if (mo.job_result.happened) {
      LogRecord r;
      r.t = t;
      r.event.kind = EventKind::kValveFinished;
      r.event.stamp_ns = DaemonClock::realtime_ns();
      r.event.valve.assign(names.name(mo.job_result.job.valve));
      r.event.outcome = mo.job_result.success                           ? Outcome::kSuccess
                        : mo.job_result.reason == fsm::Reason::kAborted ? Outcome::kAborted
                                                                        : Outcome::kFailure;
      r.event.reason.assign(fsm::to_string(mo.job_result.reason));
      r.event.e_p_m = out.status.position_error_m;
      r.event.e_o_rad = out.status.orientation_error_rad;
      r.job_success = mo.job_result.success;
      log(r, true);
    }
    if (mo.ack.happened && !mo.ack.accepted) {
      LogRecord r;
      r.t = t;
      r.event.kind = EventKind::kCommandRejected;
      r.event.stamp_ns = DaemonClock::realtime_ns();
      r.event.command_id = dds_ids[mo.ack.command_id % dds_ids.size()];
      r.event.reason.assign(mo.ack.why);
      log(r, true);
    }
    const std::uint32_t faults = out.status.faults;
    if ((faults & ~last_faults) != 0) {
      LogRecord r;
      r.t = t;
      r.event.kind = EventKind::kFault;
      r.event.stamp_ns = DaemonClock::realtime_ns();
      char buf[160];
      r.event.reason.assign(fsm::fault_names(faults, buf, sizeof buf));
      log(r, true);
    }
    last_faults = faults;
    if (robot_condition != last_condition && robot_condition != RobotCondition::kReady) {
      LogRecord r;
      r.t = t;
      r.event.kind = EventKind::kFault;
      r.event.stamp_ns = DaemonClock::realtime_ns();
      r.event.reason.assign(fault_name(robot_condition));
      log(r, true);
    }
    last_condition = robot_condition;
    if (mo.notice != fsm::Reason::kNone && mo.notice != last_notice) {
      LogRecord r;
      r.t = t;
      r.notice = true;
      r.event.kind = EventKind::kFault;
      r.event.reason.assign(fsm::to_string(mo.notice));
      log(r, false);
    }
    last_notice = mo.notice;
  }

  void fill_snapshot(const rt::CycleInfo& info, double t) noexcept {
    const fsm::Machine& m = core.machine();
    StatusSnapshot& s = snapshot;
    s.stamp_ns = DaemonClock::realtime_ns();
    s.simulator = backends.robot->simulator();
    s.state.assign(fsm::to_string(m.state()));
    s.state_phase.assign(fsm::status_name(m.state(), m.phase()));
    if (last_transition.happened) {
      s.previous_state.assign(fsm::to_string(last_transition.from));
      s.state_elapsed_s = t - last_transition.t;
    } else {
      s.state_elapsed_s = t;
    }
    s.reason.assign(fsm::to_string(m.last_reason()));
    s.has_target = m.has_job();
    if (s.has_target) {
      const fsm::Job& j = m.job();
      s.target.valve.assign(names.name(j.valve));
      s.target.direction = j.direction;
      s.target.angle_rad = j.angle_rad;
    }
    const fsm::JobQueue& q = m.queue();
    s.pending_count = static_cast<std::uint8_t>(std::min<int>(q.size(), static_cast<int>(kMaxValveTargets)));
    for (int i = 0; i < s.pending_count; ++i) {
      const fsm::Job& j = q.at(i);
      ValveTarget& v = s.pending[static_cast<std::size_t>(i)];
      v.valve.assign(names.name(j.valve));
      v.direction = j.direction;
      v.angle_rad = j.angle_rad;
    }
    s.active_arm = to_active(m);
    s.head_pan_rad = last_reading.head_pan;
    copy7(last_reading.q[0], s.left.position_rad);
    copy7(last_reading.qdot[0], s.left.velocity_rad_s);
    copy7(out.qdot[0], s.left.command_rad_s);
    copy7(last_reading.q[1], s.right.position_rad);
    copy7(last_reading.qdot[1], s.right.velocity_rad_s);
    copy7(out.qdot[1], s.right.command_rad_s);

    // The newest single estimate: the active hand camera's, moved to base with today's pose.
    const int side = static_cast<int>(m.active_arm());
    const fsm::CameraObservation& o = in.cameras[static_cast<std::size_t>(1 + side)];
    s.latest.valid = s.active_arm != ActiveArm::kNone && o.frame_ok && o.has_pose;
    if (s.latest.valid) {
      const kinematics::Pose& T =
          kinematics::forward(shell.arm(m.active_arm()), fk_data,
                              last_reading.q[static_cast<std::size_t>(side)], kinematics::ToolFrame::kCamera);
      s.latest.age_s = t - o.capture_t;
      s.latest.p_base = T * o.p_cam;
      s.latest.q_base = wheel_rotation(T.linear() * o.n_cam, T.linear() * o.led_cam);
      s.latest.alpha_rad = o.alpha;
      s.latest.beta_rad = o.beta;
      s.latest.phi_rad = o.phi;
    }
    const fsm::ValveEstimate& e = m.estimate();
    s.filtered.valid = e.valid;
    if (e.valid) {
      s.filtered.p_base = e.p_base;
      s.filtered.q_base = wheel_rotation(e.n_base, e.led_base);
      s.filtered.alpha_rad = e.alpha;
      s.filtered.beta_rad = e.beta;
      s.filtered.phi_rad = e.phi;
    }
    s.e_p_m = out.status.position_error_m;
    s.e_o_rad = out.status.orientation_error_rad;

    s.timing.cycles = info.cycle + 1;
    missed_total += info.missed_periods;
    if (info.previous_overrun) ++overruns_total;
    s.timing.missed_periods = missed_total;
    s.timing.overruns = overruns_total;
    if (info.cycle % 50 == 0) {  // scanning the histograms costs a few us: once a second
      const rt::LatencySummary w = wake_hist.summary();
      const rt::LatencySummary c = compute_hist.summary();
      s.timing.wake_p50_us = 1e-3 * static_cast<double>(w.p50_ns);
      s.timing.wake_p99_us = 1e-3 * static_cast<double>(w.p99_ns);
      s.timing.wake_max_us = 1e-3 * static_cast<double>(w.max_ns);
      s.timing.compute_p50_us = 1e-3 * static_cast<double>(c.p50_ns);
      s.timing.compute_p99_us = 1e-3 * static_cast<double>(c.p99_ns);
      s.timing.compute_max_us = 1e-3 * static_cast<double>(c.max_ns);
    }
    for (std::size_t c = 0; c < s.vision.size(); ++c) {
      // One camera a cycle, apart from the timing's: the scans would add up in one cycle.
      if (info.cycle % 50 != 10 + 10 * c) continue;
      s.vision[c].results = use_hist[c].count();
      s.vision[c].p50_ms = 1e-6 * static_cast<double>(use_hist[c].percentile(0.5));
      s.vision[c].p99_ms = 1e-6 * static_cast<double>(use_hist[c].percentile(0.99));
      s.vision[c].rejected = backends.cameras[c] ? backends.cameras[c]->rejected() : 0;
    }
    if (!rt_copied && rt_ready.load(std::memory_order_acquire)) {
      s.rt = rt_snapshot;
      rt_copied = true;
    }

    s.fault_count = 0;
    auto add_fault = [&s](const char* name) noexcept {
      if (s.fault_count < kMaxFaults) s.faults[s.fault_count++].assign(name);
    };
    for (int b = 0; b < fsm::Faults::kCount; ++b) {
      const std::uint32_t bit = 1u << b;
      if ((out.status.faults & bit) != 0) add_fault(fsm::fault_name(bit));
    }
    if (robot_condition != RobotCondition::kReady) add_fault(fault_name(robot_condition));
    if (out.status.stale_hold) add_fault("stale_hold");
    if (m.multiple_lit_valves()) add_fault("multiple_lit_valves");
    for (int c = 0; c < 3; ++c) {
      if (vision_died[static_cast<std::size_t>(c)].load(std::memory_order_relaxed))
        add_fault("vision_thread_died");
    }
  }

  static rt::CycleAction cycle_entry(void* self, const rt::CycleInfo& info) noexcept {
    return static_cast<Impl*>(self)->on_cycle(info);
  }

  // ---- the vision threads ----------------------------------------------------------------

  void vision_loop(int c) noexcept {
    set_thread_nice(5);
    CameraBackend& cam = *backends.cameras[static_cast<std::size_t>(c)];
    CameraPipeline& pipe = shell.pipeline(c);
    cv::Mat frame;
    std::uint64_t seq = 0;
    bool wanted = false;
    auto next_save = std::chrono::steady_clock::now();
    try {
      while (!stop_vision.load(std::memory_order_acquire)) {
        const bool needed = (needed_mask.load(std::memory_order_relaxed) & (1u << c)) != 0;
        if (needed != wanted) cam.set_wanted(needed);  // a camera over DDS asks for its stream
        wanted = needed;
        if (!needed) {
          std::this_thread::sleep_for(10ms);
          continue;
        }
        double capture_t = 0.0;
        if (!cam.grab(frame, capture_t)) {
          if (stop_vision.load(std::memory_order_acquire)) break;
          // A missing frame is a result too: the core counts it, and the previous one ages.
          fsm::CameraObservation missing;
          missing.seq = ++seq;
          missing.capture_t = clock.now();
          missing.frame_ok = false;
          observations[static_cast<std::size_t>(c)].write(rt::NothrowCopy<fsm::CameraObservation>(missing));
          std::this_thread::sleep_for(10ms);
          continue;
        }
        const fsm::CameraObservation o = pipe.process(frame, capture_t, ++seq);
        observations[static_cast<std::size_t>(c)].write(rt::NothrowCopy<fsm::CameraObservation>(o));
        frames[static_cast<std::size_t>(c)].fetch_add(1, std::memory_order_relaxed);
        if (!options.frames_dir.empty() && std::chrono::steady_clock::now() >= next_save &&
            frames_saved.load() < options.max_frames && o.frame_ok) {
          next_save = std::chrono::steady_clock::now() +
                      std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                          std::chrono::duration<double>(options.frames_every_s));
          save_frame(c, frame, o, pipe);
        }
      }
    } catch (const std::exception& e) {
      vision_died[static_cast<std::size_t>(c)].store(true);
      std::lock_guard lock(observe_mutex);
      vision_errors.push_back(std::string(cam.describe()) + ": " + e.what());
    } catch (...) {
      vision_died[static_cast<std::size_t>(c)].store(true);
    }
  }

  void save_frame(int c, const cv::Mat& frame, const fsm::CameraObservation& o, const CameraPipeline& pipe) {
    static constexpr const char* kNames[] = {"head", "left_hand", "right_hand"};
    cv::Mat annotated;
    const fsm::State s = static_cast<fsm::State>(state_now.load(std::memory_order_relaxed));
    annotate_frame(frame, c == 0, config.procedure.roi_band, pipe.last_detection(), o, fsm::to_string(s),
                   annotated);
    char name[64];
    const int n = frames_saved.fetch_add(1) + 1;
    std::snprintf(name, sizeof name, "%04d-%s-%s.jpg", n, kNames[c], fsm::to_string(s));
    cv::imwrite((std::filesystem::path(options.frames_dir) / name).string(), annotated);
  }

  // ---- the status thread -----------------------------------------------------------------

  void print_event(const LogRecord& r) {
    if (!options.print) return;
    const Event& e = r.event;
    switch (e.kind) {
      case EventKind::kTransition:
        std::fprintf(options.out, "[%8.2f s] %-22s -> %-22s (%s)%s%.*s  e_p %.4f m  e_o %.2f deg\n", r.t,
                     e.from_state.c_str(), e.to_state.c_str(), e.reason.c_str(),
                     e.valve.empty() ? "" : "  valve ", static_cast<int>(e.valve.view().size()),
                     e.valve.c_str(), e.e_p_m, e.e_o_rad * 180.0 / M_PI);
        break;
      case EventKind::kValveFinished:
        std::fprintf(options.out, "[%8.2f s] valve %s %s (%s)\n", r.t, e.valve.c_str(),
                     std::string(to_string(e.outcome)).c_str(), e.reason.c_str());
        break;
      case EventKind::kCommandRejected:
        std::fprintf(options.out, "[%8.2f s] command %llu rejected by the control core: %s\n", r.t,
                     static_cast<unsigned long long>(e.command_id), e.reason.c_str());
        break;
      case EventKind::kFault:
        std::fprintf(options.out, "[%8.2f s] %s %s\n", r.t,
                     r.notice ? "notice:" : "FAULT:", e.reason.c_str());
        break;
    }
    std::fflush(options.out);
  }

  void print_progress(const StatusSnapshot& s) {
    if (!options.print) return;
    std::fprintf(
        options.out,
        "[%8.2f s] state %s (%.1f s)%s%s  pending %d  e_p %.4f m e_o %.2f deg  cycles %llu wake p99 %.0f us "
        "compute p99 %.0f us missed %llu  frames %llu/%llu/%llu%s%s\n",
        clock.now(), s.state.c_str(), s.state_elapsed_s, s.has_target ? "  target " : "",
        s.has_target ? s.target.valve.c_str() : "", static_cast<int>(s.pending_count), s.e_p_m,
        s.e_o_rad * 180.0 / M_PI, static_cast<unsigned long long>(s.timing.cycles), s.timing.wake_p99_us,
        s.timing.compute_p99_us, static_cast<unsigned long long>(s.timing.missed_periods),
        static_cast<unsigned long long>(frames[0].load()), static_cast<unsigned long long>(frames[1].load()),
        static_cast<unsigned long long>(frames[2].load()), s.fault_count ? "  faults " : "",
        s.fault_count ? s.faults[0].c_str() : "");
    std::fflush(options.out);
  }

  void status_loop() noexcept {
    set_thread_nice(10);
    SystemdNotifier notifier;
    std::string last_state;
    auto last_progress = std::chrono::steady_clock::now();
    auto last_watchdog = std::chrono::steady_clock::now() - 1h;
    const auto started = std::chrono::steady_clock::now();
    auto last_demo_check = started;
    try {
      while (true) {
        const bool stopping = stop_status.load(std::memory_order_acquire);
        LogRecord r;
        while (log_queue.try_pop(r)) {
          print_event(r);
          std::lock_guard lock(observe_mutex);
          if (!r.notice) event_log.push_back(r.event);
          if (r.event.kind == EventKind::kTransition) ++report.transitions;
          if (r.event.kind == EventKind::kValveFinished)
            (r.job_success ? report.jobs_succeeded : report.jobs_failed)++;
        }
        std::uint64_t seq = 0;
        const StatusSnapshot& s = status_box.peek(&seq).value;
        const bool have = seq != 0;
        if (have) {
          {
            std::lock_guard lock(observe_mutex);
            observed = s;
          }
          const std::string state(s.state.view());
          if (state != last_state) {
            char text[200];
            std::snprintf(text, sizeof text, "%s%s%s", state.c_str(), s.has_target ? " " : "",
                          s.has_target ? s.target.valve.c_str() : "");
            (void)notifier.status(text);
            last_state = state;
          }
        }
        const auto now = std::chrono::steady_clock::now();
        if (have && now - last_progress >= std::chrono::duration<double>(options.progress_every_s)) {
          print_progress(s);
          last_progress = now;
        }
        // The watchdog follows the control thread's progress and health, not this thread's.
        if (now - last_watchdog >= 200ms) {
          bool overrun_fault = false;
          for (std::size_t f = 0; f < s.fault_count; ++f)
            overrun_fault = overrun_fault || s.faults[f] == "overruns";
          const bool healthy = control.running() && !overrun_fault;
          (void)notifier.watchdog_if_alive(cycles.load(std::memory_order_relaxed), healthy);
          last_watchdog = now;
        }
        if (options.demo && options.schedule_progress && now - last_demo_check >= 250ms) {
          last_demo_check = now;
          const ScheduleProgress p = options.schedule_progress();
          std::lock_guard lock(observe_mutex);
          report.progress = p;
          const fsm::State st = static_cast<fsm::State>(state_now.load(std::memory_order_relaxed));
          // Over once every command is judged by the world and both arms are back and still.
          if (!options.loop_schedule && p.total > 0 && p.done + p.timed_out == p.total &&
              st == fsm::State::kIdle && p.arms_at_rest) {
            report.finished_by_demo = true;
            done.store(true);
          }
        }
        if (options.max_wall_s > 0 && now - started >= std::chrono::duration<double>(options.max_wall_s)) {
          if (!done.load()) {
            std::lock_guard lock(observe_mutex);
            report.timed_out = true;
          }
          done.store(true);
        }
        if (!control.running() && started_control.load()) done.store(true);
        if (stopping) break;
        std::this_thread::sleep_for(20ms);
      }
    } catch (...) {
      // Printing failed (closed stdout): the daemon goes on without progress lines.
    }
  }

  Config config;
  ValveNames names;
  DaemonBackends backends;
  const DaemonClock& clock;
  DaemonOptions options;
  DriverShell shell;
  fsm::ControlCore& core = shell.core();
  std::optional<rt::CpuExclusion> cpu_exclusion;  // before the endpoint and the threads: outlives them
  std::unique_ptr<DdsEndpoint> endpoint;

  // Control-thread state (touched by it alone while it runs).
  fsm::CoreInputs in;
  fsm::CoreOutputs out;
  StatusSnapshot snapshot;
  RobotSample last_reading;
  RobotCommandSample last_command;
  fsm::Transition last_transition;
  std::uint32_t last_faults = 0;
  RobotCondition robot_condition = RobotCondition::kReady;  ///< from the newest reading
  RobotCondition last_condition = RobotCondition::kReady;
  fsm::Reason last_notice = fsm::Reason::kNone;
  std::uint32_t next_core_command = 0;
  std::array<std::uint64_t, 64> dds_ids{};  ///< core command id -> DDS command id (0: the schedule)
  kinematics::ArmData fk_data;
  rt::LatencyHistogram wake_hist, compute_hist;
  std::array<rt::LatencyHistogram, fsm::kCameras> use_hist{};  ///< capture -> first use, per camera
  std::array<std::uint64_t, fsm::kCameras> used_seq{};
  std::uint64_t missed_total = 0, overruns_total = 0;
  bool rt_copied = false;
  RtSetupSnapshot rt_snapshot;
  std::atomic<bool> rt_ready{false};

  // Hand-offs.
  std::array<rt::LatestValue<rt::NothrowCopy<fsm::CameraObservation>>, 3> observations;  // vision -> control
  rt::LatestValue<rt::NothrowCopy<StatusSnapshot>> status_box;                           // control -> status
  rt::SpscQueue<LogRecord, 256> log_queue;                                               // control -> status
  std::atomic<std::uint8_t> needed_mask{0};
  std::atomic<std::uint8_t> state_now{0};
  std::atomic<std::uint64_t> cycles{0};
  std::atomic<std::uint64_t> dropped{0};
  std::array<std::atomic<std::uint64_t>, 3> frames{};
  std::array<std::atomic<bool>, 3> vision_died{};
  std::atomic<int> frames_saved{0};

  // Threads.
  rt::PeriodicThread control;
  std::array<std::thread, 3> vision;
  std::thread status;
  std::atomic<bool> stop_control{false}, stop_vision{false}, stop_status{false};
  std::atomic<bool> started_control{false}, done{false}, stopped{false};

  // Observation (status thread and callers).
  mutable std::mutex observe_mutex;
  StatusSnapshot observed;
  std::vector<Event> event_log;
  std::vector<std::string> vision_errors;
  DaemonReport report;
};

Daemon::Daemon(const Config& config, const kinematics::RobotDescription& nominal, ValveNames names,
               DaemonBackends backends, const DaemonClock& clock, DaemonOptions options)
    : impl_(std::make_unique<Impl>(config, nominal, std::move(names), std::move(backends), clock,
                                   std::move(options))) {}

Daemon::~Daemon() {
  stop();
}

void Daemon::start() {
  Impl& m = *impl_;
  m.backends.robot->start();
  if (!m.backends.robot->simulator()) {
    // A robot over the wire is heard only after discovery: the first tick without a reading
    // would latch robot_silent. One that stays silent this long faults as it should.
    const auto until = std::chrono::steady_clock::now() + 5s;
    RobotSample first;
    while (std::chrono::steady_clock::now() < until &&
           !(m.backends.robot->read(first) && first.valid && first.condition == RobotCondition::kReady))
      std::this_thread::sleep_for(5ms);
  }
  m.shell.start_planner();
  for (int c = 0; c < 3; ++c) {
    if (m.backends.cameras[static_cast<std::size_t>(c)])
      m.vision[static_cast<std::size_t>(c)] = std::thread([&m, c] { m.vision_loop(c); });
  }
  rt::ThreadConfig tc;
  tc.name = "valved-control";
  tc.loop.period_ns = m.clock.wall_ns(m.config.control.period_s);
  tc.loop.max_consecutive_late = static_cast<std::uint32_t>(m.config.control.overrun_fault_count);
  tc.rt.mode = m.config.rt.policy == "enforce" ? rt::RtMode::kEnforce : rt::RtMode::kTry;
  tc.rt.priority = m.config.rt.priority;
  tc.rt.cpu = m.config.rt.cpu;
  tc.rt.lock_memory = m.config.rt.lock_memory;
  tc.rt.idle_poll = m.config.rt.idle_poll;
  rt::RtOutcome outcome = m.control.start(tc, rt::CycleCallback{&Impl::cycle_entry, &m});
  if (m.cpu_exclusion) outcome.isolation = m.cpu_exclusion->item();
  m.report.rt_outcome = outcome.describe();
  m.rt_snapshot.ok = outcome.complete();
  m.rt_snapshot.enforced = outcome.mode == rt::RtMode::kEnforce;
  m.rt_snapshot.memory_locked = outcome.memory_lock.state == rt::RtState::kObtained;
  m.rt_snapshot.priority = outcome.scheduling.state == rt::RtState::kObtained ? tc.rt.priority : 0;
  m.rt_snapshot.cpu = outcome.affinity.state == rt::RtState::kObtained ? tc.rt.cpu : -1;
  m.rt_snapshot.message.assign(m.report.rt_outcome);
  m.rt_ready.store(true, std::memory_order_release);
  m.started_control.store(true);
  if (!outcome.accepted()) {
    stop();
    throw std::runtime_error("real-time set-up refused (rt.policy enforce): " + m.report.rt_outcome);
  }
  m.status = std::thread([&m] { m.status_loop(); });
  if (m.options.print) {
    std::fprintf(m.options.out, "valved: %s\n", m.report.rt_outcome.c_str());
    std::fflush(m.options.out);
  }
  SystemdNotifier().ready();
}

void Daemon::request_stop() noexcept {
  impl_->done.store(true, std::memory_order_release);
}

bool Daemon::finished() const noexcept {
  return impl_->done.load(std::memory_order_acquire);
}

DaemonReport Daemon::stop() {
  Impl& m = *impl_;
  if (m.stopped.exchange(true)) {
    std::lock_guard lock(m.observe_mutex);
    return m.report;
  }
  SystemdNotifier().stopping();
  // 1. The control thread: zero velocity on its next cycle, then it leaves the loop.
  // (request_stop() on the loop would skip that last cycle, so it is asked for only after.)
  m.stop_control.store(true, std::memory_order_release);
  const auto deadline = std::chrono::steady_clock::now() + 2s;
  while (m.control.running() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(1ms);
  m.control.stop();
  m.backends.robot->command(RobotCommandSample{});
  m.shell.stop_planner();  // nothing asks for plans any more
  // 2. Vision.
  m.stop_vision.store(true, std::memory_order_release);
  for (auto& cam : m.backends.cameras) {
    if (cam) cam->close();
  }
  for (auto& t : m.vision) {
    if (t.joinable()) t.join();
  }
  // 3. The backend (the simulator's thread), left at zero velocity.
  m.backends.robot->stop();
  // 4. Status: it drains what the control thread left.
  m.stop_status.store(true, std::memory_order_release);
  if (m.status.joinable()) m.status.join();
  // 5. DDS: the status instance is unregistered, so operators see the robot go.
  std::uint64_t dds_dropped = 0;
  if (m.endpoint) {
    dds_dropped = m.endpoint->stats().events_dropped;
    m.endpoint.reset();
  }
  std::lock_guard lock(m.observe_mutex);
  m.report.last_command = m.last_command;
  m.report.control_cycles = m.cycles.load();
  if (m.started_control.load()) {
    m.report.loop = rt::summarize(m.control.stats());
    m.report.loop.finished = true;
  }
  for (int c = 0; c < 3; ++c) {
    m.report.frames[static_cast<std::size_t>(c)] = m.frames[static_cast<std::size_t>(c)].load();
    if (const auto& cam = m.backends.cameras[static_cast<std::size_t>(c)]) {
      m.report.camera_counters[static_cast<std::size_t>(c)] = cam->counters();
    }
    m.report.vision_died[static_cast<std::size_t>(c)] = m.vision_died[static_cast<std::size_t>(c)].load();
  }
  for (std::size_t c = 0; c < m.use_hist.size(); ++c) {
    m.report.vision_latency[c] = {m.use_hist[c].count(),
                                  1e-6 * static_cast<double>(m.use_hist[c].percentile(0.5)),
                                  1e-6 * static_cast<double>(m.use_hist[c].percentile(0.99)),
                                  m.backends.cameras[c] ? m.backends.cameras[c]->rejected() : 0};
  }
  m.report.events_dropped = m.dropped.load() + dds_dropped;
  m.report.frames_dir = m.options.frames_dir;
  m.report.frames_saved = m.frames_saved.load();
  return m.report;
}

StatusSnapshot Daemon::latest_status() const {
  std::lock_guard lock(impl_->observe_mutex);
  return impl_->observed;
}

std::vector<Event> Daemon::events() const {
  std::lock_guard lock(impl_->observe_mutex);
  return impl_->event_log;
}

RobotBackend& Daemon::robot() noexcept {
  return *impl_->backends.robot;
}

const DriverShell& Daemon::shell() const noexcept {
  return impl_->shell;
}

}  // namespace valved
