#include "daemon/drivers/lockstep/lockstep_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <random>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "daemon/backends/sim/sim_mapping.hpp"
#include "daemon/drivers/driver_shell.hpp"
#include "fsm/alignment.hpp"
#include "fsm/normal_vote.hpp"
#include "kinematics/arm.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/head.hpp"
#include "sim/world.hpp"

namespace valved {

namespace {

constexpr double kRad2Deg = 180.0 / M_PI;

}  // namespace

struct LockstepRunner::Impl {
  Impl(const Config& c, const kinematics::RobotDescription& d, const sim::Scene& s, std::uint64_t seed)
      : config(c),
        scene(s),
        world(d, s, seed, c.cameras.models()),
        shell(c, d, valve_names(s).layout()),
        fault_rng(seed ^ 0xfa17fa17fa17fa17ULL) {}

  const kinematics::Arm& arm(kinematics::Side s) const { return shell.arm(s); }

  fsm::ValveId valve_id(int flat) const { return valved::valve_id(scene, flat); }

  void record_estimate(CommandOutcome& o, int valve) {
    const fsm::Machine& m = core.machine();
    const fsm::ValveEstimate& e = m.estimate();
    if (!e.valid) return;
    const kinematics::Side side = m.active_arm();
    const sim::CameraId cam = sim::hand_camera(side);
    const sim::ValveTruth truth = world.valve_truth(valve, cam);
    kinematics::ArmData data;
    const kinematics::Pose T_base_cam =
        kinematics::forward(arm(side), data, last_q[static_cast<int>(side)], kinematics::ToolFrame::kCamera);
    const Eigen::Vector3d p_cam = T_base_cam.inverse() * e.p_base;
    const Eigen::Vector3d n_cam = T_base_cam.linear().transpose() * e.n_base;
    const Eigen::Vector3d p_true = truth.T_cam_wheel.translation();
    const Eigen::Vector3d n_true = truth.T_cam_wheel.linear().col(2);
    o.estimated = true;
    o.position_error_mm = 1000.0 * (p_cam - p_true).norm();
    o.normal_error_deg = kRad2Deg * std::acos(std::clamp(n_cam.normalized().dot(n_true), -1.0, 1.0));
    o.base_position_error_mm = 1000.0 * (e.p_base - truth.T_base_wheel.translation()).norm();
  }

  /// The active gripper in the wheel's frame (truth).
  Eigen::Isometry3d gripper_in_wheel(int valve) const {
    const kinematics::Side side = core.machine().active_arm();
    return world.valve_truth(valve, sim::hand_camera(side)).T_base_wheel.inverse() *
           world.true_pose(side, kinematics::ToolFrame::kGripper);
  }

  /// Where the fingers went in (truth): the fingertips' largest distance from the wheel axis, and
  /// the largest angle between the two axes, while the tips are past the front of the wheel
  /// (spokes and hub start 1 cm in front of its plane), over the approach line and at Turn's start.
  void track_entry(CommandOutcome& o, int valve) const {
    const Eigen::Isometry3d T_wg = gripper_in_wheel(valve);
    const Eigen::Vector3d tip = T_wg.translation();
    if (tip.z() > 0.01) return;
    o.entered = true;
    o.entry_offset_mm = std::max(o.entry_offset_mm, 1000.0 * tip.head<2>().norm());
    o.entry_tilt_deg =
        std::max(o.entry_tilt_deg, kRad2Deg * std::acos(std::clamp(-T_wg.linear()(2, 2), -1.0, 1.0)));
  }

  /// One line of ground truth about the active gripper and the job's wheel.
  std::string diagnose(int valve, double start_angle) const {
    const fsm::Machine& m = core.machine();
    const kinematics::Side side = m.active_arm();
    const sim::ValveTruth truth = world.valve_truth(valve, sim::hand_camera(side));
    const Eigen::Isometry3d T_wg = gripper_in_wheel(valve);
    const fsm::ValveId id = valve_id(valve);
    const sim::Valve& v = scene.panels[id.panel - 1].valves[id.valve - 1];
    const Eigen::Vector3d y = T_wg.linear().col(1);
    const double roll = std::atan2(y.y(), y.x());
    // The fingers' worst angular distance from the middle of a gap (0: centred; pi/n: on a spoke).
    const double gap = M_PI / v.spoke_count;
    double off = 0.0;
    for (double finger : {0.0, M_PI}) {
      const double rel = std::remainder(roll + finger - v.spoke_angle0 - gap, 2.0 * gap);
      off = std::max(off, std::abs(rel));
    }
    const double tilt = std::acos(std::clamp(-T_wg.linear().col(2).z(), -1.0, 1.0));
    // What the controller believes against the truth, in the wheel frame: the estimate's centre,
    // and the nominal model's gripper at the true joint angles (the model error).
    const Eigen::Matrix3d R_wb = truth.T_base_wheel.linear().transpose();
    const Eigen::Vector3d est_err = R_wb * (m.estimate().p_base - truth.T_base_wheel.translation());
    kinematics::ArmData data;
    const Eigen::Vector3d model_err =
        R_wb * (kinematics::forward(arm(side), data, world.true_arm(side), kinematics::ToolFrame::kGripper)
                    .translation() -
                world.true_pose(side, kinematics::ToolFrame::kGripper).translation());
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "truth: gripper in wheel x %.1f y %.1f z %.1f mm, axis tilt %.1f deg, fingers %.1f deg "
                  "off mid-gap, wheel turned %.1f deg, q7 %.1f deg; estimate off %.1f %.1f %.1f mm, "
                  "model off %.1f %.1f %.1f mm, q [%.3f %.3f %.3f %.3f %.3f %.3f %.3f]",
                  1000.0 * T_wg.translation().x(), 1000.0 * T_wg.translation().y(),
                  1000.0 * T_wg.translation().z(), kRad2Deg * tilt, kRad2Deg * off,
                  kRad2Deg * (world.valve(valve).angle - start_angle), kRad2Deg * world.true_arm(side)(6),
                  1000.0 * est_err.x(), 1000.0 * est_err.y(), 1000.0 * est_err.z(), 1000.0 * model_err.x(),
                  1000.0 * model_err.y(), 1000.0 * model_err.z(), world.true_arm(side)(0),
                  world.true_arm(side)(1), world.true_arm(side)(2), world.true_arm(side)(3),
                  world.true_arm(side)(4), world.true_arm(side)(5), world.true_arm(side)(6));
    return buf;
  }

  // Vision error statistics of the current state, for on_diagnostic.
  Eigen::Vector3d meas_sum = Eigen::Vector3d::Zero(), meas_last = Eigen::Vector3d::Zero();
  double meas_sq = 0.0, meas_dist = 0.0, meas_normal_sum = 0.0, meas_mirror_sum = 0.0;
  int meas_n = 0;
  std::size_t collisions_seen = 0;
  std::uint32_t last_request = 0;  ///< the machine's last arm request, for on_diagnostic

  Config config;
  sim::Scene scene;
  sim::World world;
  DriverShell shell;
  fsm::ControlCore& core = shell.core();
  std::array<kinematics::JointVector, 2> last_q{kinematics::JointVector::Zero(),
                                                kinematics::JointVector::Zero()};
  std::mt19937_64 fault_rng;          ///< the camera faults' draws, from the trial's seed
  std::array<cv::Mat, 3> last_frame;  ///< what a frozen camera repeats
  std::array<kinematics::JointVector, 2> last_qdot{kinematics::JointVector::Zero(),
                                                   kinematics::JointVector::Zero()};

  // The limits a command to the robot must keep (TrialResult::Unsafe).
  void check_command(TrialResult::Unsafe& u, int side, const kinematics::JointVector& q,
                     const kinematics::JointVector& qdot, double dt) {
    const kinematics::Arm& a = arm(static_cast<kinematics::Side>(side));
    constexpr double kSlack = 1e-9;
    for (int i = 0; i < kinematics::kArmJoints; ++i) {
      if (!(std::abs(qdot[i]) <= a.velocity_limit()[i] + kSlack)) ++u.speed;
      if (!(std::abs(qdot[i] - last_qdot[side][i]) <=
            config.core.joint_accel_limit * dt * (1.0 + 1e-6) + kSlack))
        ++u.accel;
      const double next = q[i] + qdot[i] * dt;
      // Moving further out from beyond a limit, or across one.
      if ((next > a.upper()[i] + kSlack && qdot[i] > 0.0) || (next < a.lower()[i] - kSlack && qdot[i] < 0.0))
        ++u.position;
    }
    last_qdot[side] = qdot;
  }
};

LockstepRunner::LockstepRunner(const Config& config, const kinematics::RobotDescription& nominal,
                               const sim::Scene& scene, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(config, nominal, scene, seed)) {}

LockstepRunner::~LockstepRunner() = default;

const DriverShell& LockstepRunner::shell() const noexcept {
  return impl_->shell;
}

TrialResult LockstepRunner::run(const RunOptions& options) {
  Impl& m = *impl_;
  const auto wall0 = std::chrono::steady_clock::now();
  TrialResult result;
  const double dt = m.config.control.period_s;
  const std::array<double, 3> frame_period{1.0 / m.config.cameras.head.fps,
                                           1.0 / m.config.cameras.left_hand.fps,
                                           1.0 / m.config.cameras.right_hand.fps};
  std::array<double, 3> next_frame{0.0, 0.0, 0.0};
  std::array<std::uint64_t, 3> seq{0, 0, 0};
  cv::Mat frame;

  // Operator commands waiting to be forwarded (one per tick), and the schedule commands whose
  // jobs the machine runs, in the order it runs them.
  std::deque<fsm::Command> to_send;
  std::deque<int> jobs;
  std::vector<CommandOutcome> outcomes(m.scene.schedule.size());
  std::vector<bool> judged(m.scene.schedule.size(), false);
  std::vector<int> valve_of(m.scene.schedule.size(), -1);
  for (std::size_t i = 0; i < m.scene.schedule.size(); ++i) {
    const auto& sc = m.scene.schedule[i];
    outcomes[i].command = static_cast<int>(i);
    outcomes[i].valve =
        sim::qualified_name(m.scene, m.valve_id(sc.valve).panel - 1, m.valve_id(sc.valve).valve - 1);
    outcomes[i].direction = kinematics::to_string(sc.direction);
    outcomes[i].angle_deg = sc.angle * kRad2Deg;
    valve_of[i] = sc.valve;
  }
  // A finished job is judged a little later, once the arm has come to rest at its looking pose.
  struct PendingJudgement {
    int command;
    double at;
    bool machine_success;
    std::string machine_reason;
    kinematics::Side side;
    Eigen::Vector3d p_looking_hand;
    bool cut_short = false;  ///< the next job began first: judged where the arm is, moving or not
  };
  std::deque<PendingJudgement> pending;
  std::uint32_t command_id = 0;
  std::vector<int> command_of_id;  ///< the schedule command each core command id (from 1) was sent for
  command_of_id.reserve(m.scene.schedule.size());  // each command is lit once: no growth mid-run
  int judged_count = 0;
  double window_start = 0.0;  ///< collisions from here on are the next judged command's

  fsm::CoreInputs in;
  fsm::CoreOutputs out;
  double t = 0.0;
  // Results on their way to the core, per camera, and the newest arrived one (a latest-value box).
  struct InFlight {
    double at;
    fsm::CameraObservation observation;
  };
  std::array<std::deque<InFlight>, 3> in_flight;
  auto deliver = [&](int c) {
    bool arrived = false;
    while (!in_flight[c].empty() && in_flight[c].front().at <= t + 1e-9) {
      in.cameras[c] = in_flight[c].front().observation;
      in_flight[c].pop_front();
      arrived = true;
    }
    if (arrived && options.record_vision_latency)
      result.vision_latency_s.push_back(std::max(0.0, t - in.cameras[c].capture_t));
  };
  double least_clearance = std::numeric_limits<double>::infinity();
  // A camera's frame at its own capture time f (on its fps grid, between control ticks):
  // rendered from the world as it is then and processed; the result leaves for the core.
  const CameraFaults& faults = options.camera_faults;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  auto capture = [&](int c, double f) {
    ++seq[c];
    if (faults.any()) {
      // Drawn for every frame, so one fault's draws do not shift another's.
      const double u_drop = uniform(m.fault_rng), u_garbage = uniform(m.fault_rng),
                   u_size = uniform(m.fault_rng);
      if (u_drop < faults.drop_rate || faults.in_burst(f, faults.drop_burst_s)) {
        ++result.frames_faulted;  // lost on the way: the vision thread never sees it
        return;
      }
      if (faults.in_burst(f, faults.freeze_burst_s) && !m.last_frame[c].empty()) {
        m.last_frame[c].copyTo(frame);  // the driver hands the same image again, newly stamped
        ++result.frames_faulted;
      } else {
        m.world.render(static_cast<sim::CameraId>(c), frame);
        frame.copyTo(m.last_frame[c]);
        if (u_garbage < faults.garbage_rate) {
          cv::randu(frame, cv::Scalar::all(0), cv::Scalar::all(256));
          ++result.frames_faulted;
        } else if (u_size < faults.wrong_size_rate) {
          cv::resize(frame, frame, cv::Size(frame.cols / 2, frame.rows / 2));
          ++result.frames_faulted;
        }
      }
    } else {
      m.world.render(static_cast<sim::CameraId>(c), frame);
    }
    const fsm::CameraObservation o = m.shell.pipeline(c).process(frame, f, seq[c]);
    const double delay = (options.vision_latency ? m.world.draw_frame_latency() : 0.0) + faults.delay_s;
    in_flight[c].push_back({std::max(f + delay, in_flight[c].empty() ? f : in_flight[c].back().at), o});
    ++result.frames;
    if ((options.on_diagnostic || options.on_estimate) && c > 0 && o.has_pose && !jobs.empty()) {
      // The hand camera's measurement against the truth, in the true camera's frame.
      const sim::ValveTruth tr = m.world.valve_truth(valve_of[jobs.front()], static_cast<sim::CameraId>(c));
      const Eigen::Vector3d e = o.p_cam - tr.T_cam_wheel.translation();
      const Eigen::Vector3d n_true = tr.T_cam_wheel.linear().col(2);
      const double n_err = std::acos(std::clamp(o.n_cam.normalized().dot(n_true), -1.0, 1.0));
      if (options.on_estimate) options.on_estimate(f, o.p_cam, tr.T_cam_wheel.translation(), n_err);
      m.meas_sum += e;
      m.meas_sq += e.squaredNorm();
      m.meas_n += 1;
      m.meas_last = e;
      m.meas_dist = tr.T_cam_wheel.translation().norm();
      const Eigen::Vector3d n_mirror = fsm::NormalVote::mirror_about(o.n_cam.normalized(), o.p_cam);
      m.meas_normal_sum += n_err;
      m.meas_mirror_sum += std::acos(std::clamp(n_mirror.dot(n_true), -1.0, 1.0));
    }
    if (options.on_frame) options.on_frame(f, c, frame, o);
  };
  // The world from now to `until`, stopped at every frame a needed camera captures on the way.
  auto advance = [&](double until) {
    for (;;) {
      int c = 0;
      for (int k = 1; k < 3; ++k)
        if (next_frame[k] < next_frame[c]) c = k;
      const double f = next_frame[c];
      if (f > until + 1e-9) break;
      next_frame[c] += frame_period[c];
      if (!m.shell.camera_needed(c)) continue;
      if (f > m.world.time()) m.world.step(f - m.world.time());
      capture(c, f);
    }
    if (until > m.world.time()) m.world.step(until - m.world.time());
  };
  while (t <= options.max_sim_time_s) {
    // The operator.
    sim::OperatorEvent ev;
    while (m.world.poll_event(ev)) {
      if (ev.kind == sim::OperatorEvent::Kind::kLit) {
        fsm::Command c = lit_command(m.scene, ev);
        c.id = ++command_id;
        to_send.push_back(c);
        jobs.push_back(ev.command);
        command_of_id.push_back(ev.command);
      } else if (ev.kind == sim::OperatorEvent::Kind::kTimedOut) {
        const int k = ev.command;
        if (!judged[k]) {
          judged[k] = true;
          ++judged_count;
          outcomes[k].success = false;
          outcomes[k].reason = "operator timed out";
          outcomes[k].finished_s = t;
          if (options.on_outcome) options.on_outcome(outcomes[k]);
        }
      }
    }

    // Results that have arrived by this tick (each camera's newest, as its latest-value box).
    for (int c = 0; c < 3; ++c) deliver(c);

    // The robot's reading and the tick.
    const sim::ArmReading l = m.world.read_arm(kinematics::Side::kLeft);
    const sim::ArmReading r = m.world.read_arm(kinematics::Side::kRight);
    const sim::HeadReading h = m.world.read_head();
    in.t = t;
    in.robot.valid = true;
    in.robot.stamp_t = t;
    in.robot.q = {l.position, r.position};
    in.robot.head_pan = h.pan;
    m.last_q = in.robot.q;
    in.command = {};
    if (!to_send.empty()) {
      in.command = to_send.front();
      to_send.pop_front();
    }
    m.core.tick(in, out);
    ++result.ticks;
    if (options.on_tick) options.on_tick(t, out, m.core);
    for (int side = 0; side < 2; ++side)
      m.check_command(result.unsafe, side, in.robot.q[side], out.qdot[side], dt);
    m.world.set_arm_velocity(kinematics::Side::kLeft, out.qdot[0]);
    m.world.set_arm_velocity(kinematics::Side::kRight, out.qdot[1]);
    m.world.set_head_velocity(out.head_velocity);

    const fsm::Outputs& mo = out.machine;
    if (mo.ack.happened && !mo.ack.accepted && mo.ack.command_id >= 1 &&
        mo.ack.command_id <= command_of_id.size()) {
      // The machine refused the command: it is judged now, with the machine's reason, rather
      // than left waiting for a job that never comes.
      const int k = command_of_id[mo.ack.command_id - 1];
      const auto it = std::find(jobs.begin(), jobs.end(), k);
      if (it != jobs.end()) jobs.erase(it);
      if (!judged[k]) {
        judged[k] = true;
        ++judged_count;
        outcomes[k].success = false;
        outcomes[k].reason = std::string("rejected: ") + mo.ack.why;
        outcomes[k].finished_s = t;
        if (options.on_outcome) options.on_outcome(outcomes[k]);
      }
    }
    if (options.on_diagnostic && mo.arm.id != m.last_request) {
      // Each new motion, with how long the one before it took: where a step spends its time.
      static constexpr const char* kModes[] = {"hold", "pose", "line", "turn", "joint"};
      const kinematics::JointVector& q = in.robot.q[mo.arm.side == kinematics::Side::kLeft ? 0 : 1];
      char buf[240];
      std::snprintf(
          buf, sizeof buf,
          "arm request %u: %s %s (%s frame) in %s, arms %.3f m apart, from q [%.3f %.3f %.3f %.3f %.3f "
          "%.3f %.3f]",
          mo.arm.id, mo.arm.side == kinematics::Side::kLeft ? "left" : "right",
          kModes[static_cast<int>(mo.arm.mode)],
          mo.arm.frame == kinematics::ToolFrame::kCamera ? "camera" : "gripper",
          fsm::to_string(m.core.machine().state()), m.world.arm_clearance(), q[0], q[1], q[2], q[3], q[4],
          q[5], q[6]);
      options.on_diagnostic(t, buf);
      const fsm::PosturePlan& p = out.status.plan;
      if (out.status.plan_request == mo.arm.id) {
        const kinematics::Pose& g = mo.arm.target;
        std::snprintf(buf, sizeof buf, "  ; to p [%.3f %.3f %.3f] z [%.3f %.3f %.3f] y [%.3f %.3f %.3f]",
                      g.translation().x(), g.translation().y(), g.translation().z(), g.linear()(0, 2),
                      g.linear()(1, 2), g.linear()(2, 2), g.linear()(0, 1), g.linear()(1, 1),
                      g.linear()(2, 1));
        options.on_diagnostic(t, buf);
        if (!p.found) {
          std::snprintf(
              buf, sizeof buf,
              "  ; planned: no posture (refused: %d no IK, %d no line, %d turn at a stop, %d other arm, %d "
              "wheel plane)",
              p.refused.no_ik, p.refused.no_line, p.refused.turn_stop, p.refused.other_arm,
              p.refused.wheel_plane);
        } else {
          std::snprintf(buf, sizeof buf,
                        "  ; planned: seed %d, margin %.2f, %s, to q [%.3f %.3f %.3f %.3f %.3f %.3f %.3f]",
                        p.seed, p.margin,
                        p.joint_move ? (p.has_backoff ? "joint move via back-off" : "joint move") : "servo",
                        p.q[0], p.q[1], p.q[2], p.q[3], p.q[4], p.q[5], p.q[6]);
        }
        options.on_diagnostic(t, buf);
      }
    }
    if (options.on_diagnostic && mo.reach.ask) {
      char buf[120];
      std::snprintf(buf, sizeof buf, "reach of the %s arm: %s, margin %.3f",
                    mo.reach.side == kinematics::Side::kLeft ? "left" : "right",
                    out.status.reach.reachable ? "reachable" : "unreachable", out.status.reach.margin);
      options.on_diagnostic(t, buf);
    }
    m.last_request = mo.arm.id;
    if (mo.transition.happened) {
      if (mo.transition.reason == fsm::Reason::kNewJob ||
          mo.transition.reason == fsm::Reason::kValveOnSamePanel) {
        // The next job starts before the second a judgement waits for the arm to settle: the
        // finished job is judged where its return left the arm, before it moves on (still
        // converging on the looking pose, so not for being at rest).
        for (PendingJudgement& p : pending) {
          p.cut_short = p.at > t;
          p.at = std::min(p.at, t);
        }
      }
      if (mo.transition.to == fsm::State::kAlignment && mo.transition.reason == fsm::Reason::kEstimateReady &&
          !jobs.empty()) {
        m.record_estimate(outcomes[jobs.front()], valve_of[jobs.front()]);
      }
      if (options.on_transition) options.on_transition(t, mo.transition, m.core);
      const fsm::State to = mo.transition.to;
      if (to == fsm::State::kTurn && !jobs.empty())
        m.track_entry(outcomes[jobs.front()], valve_of[jobs.front()]);
      if (options.on_diagnostic && !jobs.empty() &&
          (to == fsm::State::kApproach || to == fsm::State::kTurn || to == fsm::State::kRetract ||
           fsm::is_reach_limit(mo.transition.reason) || fsm::is_no_arm_left(mo.transition.reason))) {
        const int k = jobs.front();
        options.on_diagnostic(t, m.diagnose(valve_of[k], m.world.commands()[k].start_angle));
      }
      if (options.on_diagnostic && !jobs.empty() && to == fsm::State::kArmSearch) {
        // Where step 2 looks from, against the true wheel: a view far off its axis sees the
        // LEDs foreshortened, or not at all.
        const kinematics::Pose& look = m.core.machine().looking_pose();
        const Eigen::Isometry3d T_bw =
            m.world.valve_truth(valve_of[jobs.front()], sim::CameraId::kHead).T_base_wheel;
        const Eigen::Vector3d sight = (T_bw.translation() - look.translation());
        const double off_normal =
            std::acos(std::clamp(std::abs(sight.normalized().dot(T_bw.linear().col(2))), 0.0, 1.0));
        const double off_view =
            std::acos(std::clamp(sight.normalized().dot(look.linear().col(2)), -1.0, 1.0));
        char buf[200];
        std::snprintf(
            buf, sizeof buf,
            "looking from [%.3f %.3f %.3f], %.0f mm from the wheel, %.1f deg off its normal, %.1f deg "
            "off the view axis",
            look.translation().x(), look.translation().y(), look.translation().z(), 1000 * sight.norm(),
            kRad2Deg * off_normal, kRad2Deg * off_view);
        options.on_diagnostic(t, buf);
      }
      if (options.on_diagnostic && m.meas_n > 0) {
        char buf[200];
        const Eigen::Vector3d mean = m.meas_sum / m.meas_n;
        std::snprintf(buf, sizeof buf,
                      "vision in %s: %d frames, mean error %.1f %.1f %.1f mm (rms %.1f), last %.1f %.1f %.1f "
                      "at %.0f mm",
                      fsm::to_string(mo.transition.from), m.meas_n, 1000 * mean.x(), 1000 * mean.y(),
                      1000 * mean.z(), 1000 * std::sqrt(m.meas_sq / m.meas_n), 1000 * m.meas_last.x(),
                      1000 * m.meas_last.y(), 1000 * m.meas_last.z(), 1000 * m.meas_dist);
        options.on_diagnostic(t, buf);
        char nb[120];
        std::snprintf(nb, sizeof nb, "; normal error %.1f deg (its mirror %.1f)",
                      kRad2Deg * m.meas_normal_sum / m.meas_n, kRad2Deg * m.meas_mirror_sum / m.meas_n);
        options.on_diagnostic(t, std::string("  ") + nb);
        m.meas_normal_sum = m.meas_mirror_sum = 0.0;
        m.meas_sum.setZero();
        m.meas_sq = 0.0;
        m.meas_n = 0;
      }
    }
    if (mo.job_result.happened && !jobs.empty()) {
      const int k = jobs.front();
      jobs.pop_front();
      const fsm::Machine& mach = m.core.machine();
      const kinematics::Side side = mach.active_arm();
      // Where the machine looked from for this job (the head's fix may have moved it off p_l).
      const kinematics::Pose looking = mach.looking_pose();
      const kinematics::Arm& a = m.arm(side);
      const kinematics::Pose cam_to_hand = a.wrist_to_tool(kinematics::ToolFrame::kCamera).inverse() *
                                           a.wrist_to_tool(kinematics::ToolFrame::kHand);
      pending.push_back({k, t + 1.0, mo.job_result.success, fsm::to_string(mo.job_result.reason), side,
                         (looking * cam_to_hand).translation()});
    }
    while (!pending.empty() && t >= pending.front().at) {
      const PendingJudgement p = pending.front();
      pending.pop_front();
      if (judged[p.command]) continue;
      sim::TrialCriteria criteria;
      if (p.cut_short) criteria.rest_speed = std::numeric_limits<double>::infinity();
      criteria.window_start_s = window_start;
      const sim::TrialVerdict v = sim::judge_trial(m.world, p.command, p.side, p.p_looking_hand, criteria);
      CommandOutcome& o = outcomes[p.command];
      o.success = p.machine_success && v.success;
      o.reason = !p.machine_success ? p.machine_reason : v.reason;
      o.arm = p.side == kinematics::Side::kLeft ? "left" : "right";
      o.turned_deg = v.turned_angle * kRad2Deg;
      o.collisions = v.collisions;
      o.collision_after_turn = v.collision_after_turn;
      for (const sim::Collision& c : m.world.collisions()) {
        if (c.time_s <= window_start) continue;
        char buf[96];
        std::snprintf(buf, sizeof buf, "t=%.2f %s/%s depth %.1f mm", c.time_s, sim::to_string(c.part),
                      sim::to_string(c.obstacle), 1000.0 * c.depth);
        o.first_collision = buf;
        break;
      }
      window_start = t;
      o.finished_s = t;
      judged[p.command] = true;
      ++judged_count;
      if (options.on_outcome) options.on_outcome(o);
    }

    advance(t + dt);
    least_clearance = std::min(least_clearance, m.world.arm_clearance());
    if (m.core.machine().state() == fsm::State::kApproach && !jobs.empty())
      m.track_entry(outcomes[jobs.front()], valve_of[jobs.front()]);
    t += dt;
    if (options.on_diagnostic) {
      // Every contact as it happens, with what the machine was doing.
      const auto& cs = m.world.collisions();
      for (; m.collisions_seen < cs.size(); ++m.collisions_seen) {
        const sim::Collision& c = cs[m.collisions_seen];
        char buf[200];
        std::snprintf(buf, sizeof buf, "collision: %s arm %s on %s (panel %d valve %d) depth %.1f mm in %s",
                      c.side == kinematics::Side::kLeft ? "left" : "right", sim::to_string(c.part),
                      sim::to_string(c.obstacle), c.panel, c.valve, 1000.0 * c.depth,
                      fsm::to_string(m.core.machine().state()));
        std::string line = buf;
        if (c.valve >= 0) {
          // Where the gripper was in that wheel's frame: which way it came in.
          const Eigen::Isometry3d T_wg =
              m.world.valve_truth(c.valve, sim::hand_camera(c.side)).T_base_wheel.inverse() *
              m.world.true_pose(c.side, kinematics::ToolFrame::kGripper);
          std::snprintf(buf, sizeof buf, "; gripper in wheel x %.1f y %.1f z %.1f mm, axis z %.2f %.2f %.2f",
                        1000.0 * T_wg.translation().x(), 1000.0 * T_wg.translation().y(),
                        1000.0 * T_wg.translation().z(), T_wg.linear()(0, 2), T_wg.linear()(1, 2),
                        T_wg.linear()(2, 2));
          line += buf;
        } else if (c.obstacle == sim::Obstacle::kOtherArm) {
          // Where both arms were: which of them came into the other's way.
          for (const kinematics::Side s : {kinematics::Side::kLeft, kinematics::Side::kRight}) {
            const Eigen::Vector3d g = m.world.true_pose(s, kinematics::ToolFrame::kGripper).translation();
            const kinematics::JointVector& q = m.world.true_arm(s);
            std::snprintf(buf, sizeof buf, "; %s gripper %.2f %.2f %.2f q %.2f %.2f %.2f %.2f %.2f %.2f %.2f",
                          s == kinematics::Side::kLeft ? "left" : "right", g.x(), g.y(), g.z(), q[0], q[1],
                          q[2], q[3], q[4], q[5], q[6]);
            line += buf;
          }
        }
        options.on_diagnostic(t, line);
      }
    }
    if (options.stop_when_done && judged_count == static_cast<int>(outcomes.size())) break;
  }
  for (std::size_t k = 0; k < outcomes.size(); ++k) {
    if (!judged[k]) {
      outcomes[k].success = false;
      outcomes[k].reason = std::string("not finished within ") + std::to_string(options.max_sim_time_s) +
                           " s (state " + fsm::to_string(m.core.machine().state()) + ")";
      outcomes[k].finished_s = t;
      if (options.on_outcome) options.on_outcome(outcomes[k]);
    }
  }
  result.commands = outcomes;
  result.sim_time_s = t;
  result.arm_clearance_m = least_clearance;
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  // The whole run is judged, not only the jobs' windows: a contact after the last judgement (a
  // run that goes on) fails the trial too.
  result.collisions = m.world.collision_count();
  for (const auto& o : outcomes) {
    if (o.collisions == 0) continue;
    result.first_collision_after_turn = o.collision_after_turn;
    break;
  }
  result.all_succeeded = result.collisions == 0;
  for (const auto& o : outcomes) result.all_succeeded = result.all_succeeded && o.success;
  return result;
}

}  // namespace valved
