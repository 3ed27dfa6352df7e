#include "fsm/control_core.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fsm/normal_vote.hpp"
#include "fsm/posture_plan.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/joint_turn.hpp"

namespace fsm {

using kinematics::JointVector;
using kinematics::Pose;

namespace {

// The arm guard looks this far ahead along the command: a joint at the speed limit brakes to rest
// within it at the acceleration limit (1 rad/s at 6 rad/s^2: 0.17 s).
constexpr double kGuardLookaheadS = 0.25;
// A planned joint-space move brakes at this share of the ramp's acceleration limit (1 rad/s at
// 1.5 rad/s^2: the last third of a radian), leaving the ramp the rest to follow with.
constexpr double kJointBrakingShare = 0.25;

bool finite(const JointVector& v) {
  return v.allFinite();
}

}  // namespace

namespace {

/// The machine's parameters with the last joints' limits and sense taken from the arm model, and
/// the park postures kept inside the limits less the margin (a joint move never ends at a stop).
MachineParams with_arm_model(MachineParams m, const kinematics::Arm& left, const kinematics::Arm& right,
                             const kinematics::ControllerParams& c) noexcept {
  const kinematics::Arm* arms[2] = {&left, &right};
  for (int s = 0; s < 2; ++s) {
    const int last = kinematics::kArmJoints - 1;
    m.wrist_lower_rad[s] = arms[s]->lower()[last] + c.joint_limit_margin;
    m.wrist_upper_rad[s] = arms[s]->upper()[last] - c.joint_limit_margin;
    m.wrist_axis_sign[s] = kinematics::last_joint_sense(*arms[s], kinematics::ToolFrame::kGripper);
    const kinematics::JointVector margin = kinematics::JointVector::Constant(c.joint_limit_margin);
    m.park_q[s] = m.park_q[s].cwiseMax(arms[s]->lower() + margin).cwiseMin(arms[s]->upper() - margin);
  }
  return m;
}

}  // namespace

ControlCore::ControlCore(const kinematics::Arm& left, const kinematics::Arm& right,
                         const kinematics::Head& head, const CoreParams& params,
                         PlannerPort* planner) noexcept
    : arms_{&left, &right},
      head_(&head),
      params_(params),
      machine_(with_arm_model(params.machine, left, right, params.control)),
      inline_planner_(left, right, params),
      planner_(planner != nullptr ? planner : &inline_planner_) {
  line_control_ = params.control;
  line_control_.damping_max = std::max(params.control.damping_min, params.line_damping_max);
  line_control_.kp = params.line_kp;
  // A line's reference moves: its small tracking error is lag, not a tail to hurry.
  line_control_.min_speed_m_s = 0.0;
  line_control_.min_angular_speed_rad_s = 0.0;
  history_t_.fill(-1.0);
}

int ControlCore::history_at(double t, bool or_oldest) const noexcept {
  const double limit = t + 1e-9;
  int found = -1;
  int oldest = -1;
  if (history_ordered_ >= history_filled_) {
    // Stamps in time order (always, unless the reading's clock stepped back): walk back from the
    // newest slot; the answer is usually one of the last few readings, capture being recent.
    // Equal stamps are adjacent then, so the walk sees them all and keeps the lowest slot, as the
    // full scan below does.
    const int first = (history_next_ - history_filled_ + kHistory) % kHistory;
    if (history_filled_ > 0 && history_t_[first] >= 0.0 && limit < history_t_[first]) {
      // Older than every reading (a result from long ago): no walk through them all.
      if (!or_oldest) return -1;
      oldest = first;
      for (int n = 1, k = first; n < history_filled_; ++n) {
        k = (k + 1) % kHistory;
        if (history_t_[k] != history_t_[first]) break;
        oldest = std::min(oldest, k);
      }
      return oldest;
    }
    int i = history_next_;
    for (int n = 0; n < history_filled_; ++n) {
      i = (i == 0 ? kHistory : i) - 1;
      const double st = history_t_[i];
      if (st < 0.0) continue;
      if (found >= 0) {
        if (st != history_t_[found]) break;
        found = std::min(found, i);
      } else if (st <= limit) {
        found = i;
      } else if (oldest < 0 || st < history_t_[oldest] || (st == history_t_[oldest] && i < oldest)) {
        oldest = i;
      }
    }
    return found >= 0 ? found : or_oldest ? oldest : -1;
  }
  for (int i = 0; i < kHistory; ++i) {
    const double st = history_t_[i];
    if (st < 0.0) continue;
    if (st <= limit) {
      if (found < 0 || st > history_t_[found]) found = i;
    } else if (oldest < 0 || st < history_t_[oldest]) {
      oldest = i;
    }
  }
  return found >= 0 ? found : or_oldest ? oldest : -1;
}

const Pose& ControlCore::camera_pose_at(int side, double t) const noexcept {
  // The newest record taken at or before t; the oldest if t is older than the history.
  const int i = history_at(t, true);
  return i >= 0 ? camera_history_[side][i] : machine_in_.arms[side].camera;
}

double ControlCore::head_pan_at(double t) const noexcept {
  const int i = history_at(t, false);
  return i >= 0 ? head_history_pan_[i] : machine_in_.head_angle;
}

HandView ControlCore::hand_view(int side, const CameraObservation& o, double now) const noexcept {
  HandView v;
  v.seq = o.seq;
  const double age = now - o.capture_t;
  v.fresh = o.seq > 0 && o.frame_ok && age <= params_.max_measurement_age_s && age >= -0.05;
  if (!v.fresh) return v;
  v.lit_sets = o.lit_sets;
  v.has_pose = o.has_pose && o.lit_sets == 1 && o.p_cam.allFinite() && o.n_cam.allFinite() &&
               o.led_cam.allFinite() && o.n_cam.norm() > 0.5;
  if (!v.has_pose) return v;
  const Pose& t_base_cam = camera_pose_at(side, o.capture_t);
  v.p_base = t_base_cam * o.p_cam;
  v.n_base = t_base_cam.linear() * o.n_cam.normalized();
  v.n_mirror_base = t_base_cam.linear() * NormalVote::mirror_about(o.n_cam.normalized(), o.p_cam);
  v.led_base = t_base_cam.linear() * o.led_cam;
  v.p_cam = o.p_cam;
  v.alpha = o.alpha;
  v.beta = o.beta;
  v.phi = o.phi;
  return v;
}

bool ControlCore::joint_step(const CoreInputs& in, const JointVector& q, const JointVector& goal,
                             JointVector& qdot, bool& unreachable) noexcept {
  // Straight in joint space, every joint arriving together (the path a planned move took, so
  // the way back is the same path); braking at a quarter of the ramp's limit, so it arrives in
  // finite time (a speed proportional to the rest took 2 s over the last half radian).
  const JointVector dq = goal - q;
  const double worst = dq.cwiseAbs().maxCoeff();
  if (worst < 0.01) return true;
  const double braking = std::sqrt(2.0 * kJointBrakingShare * params_.joint_accel_limit * worst);
  qdot = dq * (std::min(params_.plan_joint_speed, braking) / worst);
  note_progress(worst, in.t, false);
  unreachable = in.t - best_error_t_ > params_.stall_timeout_s;
  return false;
}

bool ControlCore::plan_answered(PlanAnswer& answer) noexcept {
  if (!plan_posted_) plan_posted_ = planner_->post(plan_);
  if (!plan_posted_ || !planner_->take(PlanChannel::kMotion, plan_.id, answer)) return false;
  pending_plan_ = false;
  return true;
}

void ControlCore::ask_plan(PlanKind kind, const ArmRequest& req, const JointVector& q,
                           const kinematics::CentreLine& other, double apart) noexcept {
  plan_.id = ++plan_serial_;
  plan_.kind = kind;
  plan_.side = req.side;
  plan_.q = q;
  plan_.other = other;
  plan_.apart_m = apart;
  plan_.motion = req;
  plan_.goal = plan_q_;
  pending_plan_ = true;
  plan_posted_ = false;
}

void ControlCore::apply_plan(const PlanAnswer& a) noexcept {
  switch (a.kind) {
    case PlanKind::kPosture:
      no_posture_ = !a.plan.found;
      status_.plan_request = plan_.motion.id;
      status_.plan = a.plan;
      joint_move_ = a.plan.found && a.plan.joint_move;
      retreat_ = joint_move_ && a.retreat;
      if (retreat_) {
        retreat_pose_ = a.retreat_pose;
        retreat_apart_start_ = plan_.apart_m;
      }
      joint_path_checked_ = false;
      // In joint space only to the posture behind the target; the servo comes in from there.
      plan_q_ = a.plan.has_backoff ? a.plan.q_backoff : a.plan.q;
      break;
    case PlanKind::kJointPath:
      // A joint-space move that would pass through the other arm is not made: unreachable at once.
      joint_refused_ = !a.clear;
      break;
    case PlanKind::kLegs:
      joint_path_checked_ = true;
      feedback_.joint_started = true;
      feedback_.joint_from = plan_.q;
      legs_ = a.legs;
      leg_ = 0;
      joint_refused_ = !a.clear;
      break;
    case PlanKind::kReach:
      break;
  }
}

void ControlCore::collect_reach() noexcept {
  if (!pending_reach_) return;
  if (!reach_posted_) reach_posted_ = planner_->post(reach_plan_);
  PlanAnswer a;
  if (!reach_posted_ || !planner_->take(PlanChannel::kReach, reach_plan_.id, a)) return;
  pending_reach_ = false;
  machine_in_.reach = a.reach;
  status_.reach = a.reach;
}

kinematics::CentreLine ControlCore::centre_line_now(int side) const noexcept {
  const auto& j = data_[side].joint_position;
  return {j[1], j[3], j[5], machine_in_.arms[side].gripper.translation()};
}

void ControlCore::note_progress(double err, double t, bool moving) noexcept {
  if (err < best_error_ - 1e-3 || moving) {
    best_error_ = std::min(best_error_, err);
    best_error_t_ = t;
  }
}

void ControlCore::restart_progress(double t) noexcept {
  best_error_ = 1e9;
  best_error_t_ = t;
}

void ControlCore::run_arm(const CoreInputs& in, const ArmRequest& req, CoreOutputs& out) noexcept {
  const int side = static_cast<int>(req.side);
  const kinematics::Arm& arm = *arms_[side];
  const JointVector& q = machine_in_.arms[side].q;
  const auto& cp = params_.control;

  // The other arm holds where it stands while this one moves. Both lines from this tick's
  // reading, whose forward kinematics left the joints' positions in data_.
  const int o = 1 - side;
  const kinematics::CentreLine other = centre_line_now(o);
  const double apart = machine_in_.arms_apart_m;  // the two lines' distance, from tick()
  if (req.id != active_id_) {
    active_id_ = req.id;
    converged_ticks_ = 0;
    restart_progress(in.t);
    feedback_ = {req.id, false, false, false, JointVector::Zero()};
    joint_move_ = false;
    joint_refused_ = false;
    no_posture_ = false;
    pending_plan_ = false;
    const bool planned_pose = req.mode == ArmMode::kPose && req.plan;
    // The plan is asked for here; the motion starts once it is answered.
    if (req.mode == ArmMode::kJoint || planned_pose)
      ask_plan(planned_pose ? PlanKind::kPosture : PlanKind::kJointPath, req, q, other, apart);
    if (req.mode == ArmMode::kLine) {
      const Pose start = kinematics::forward(arm, data_[side], q, req.frame);
      const Eigen::Vector3d d = req.target.translation() - start.translation();
      line_ = kinematics::LineReference(start, d, d.norm(), req.speed, params_.line_accel_m_s2);
      line_t0_ = in.t;
      line_end_ = req.target.translation();
    } else if (req.mode == ArmMode::kTurn) {
      turn_ = kinematics::plan_turn(
          arm, cp, q, std::abs(req.turn_rad),
          req.turn_rad >= 0.0 ? kinematics::Direction::kClockwise : kinematics::Direction::kCounterClockwise);
    }
  }

  // Only a tick the law runs on reports its terms (joint moves and turns have none).
  status_.error.setZero();
  status_.u.setZero();
  status_.u_opt.setZero();
  if (pending_plan_) {
    PlanAnswer a;
    if (!plan_answered(a)) {
      // The arm holds (the ramp brings it to rest) until its plan is there.
      feedback_.reached = false;
      feedback_.unreachable = false;
      out.qdot[side].setZero();
      return;
    }
    apply_plan(a);
  }

  JointVector desired = JointVector::Zero();
  bool reached = false;
  bool unreachable = false;
  switch (req.mode) {
    case ArmMode::kHold:
      reached = true;
      break;
    case ArmMode::kPose:
      if (no_posture_) {
        unreachable = true;
        break;
      }
      if (joint_move_ && retreat_) {
        // Out along the gripper's own axis first, orientation kept; a stall there ends it.
        const kinematics::ControlStep s =
            kinematics::control_step(arm, data_[side], cp, q, retreat_pose_, kinematics::ToolFrame::kGripper);
        desired = s.qdot;
        note_progress(s.position_error_m + 0.1 * s.orientation_error_rad, in.t, false);
        const bool closing = kinematics::closing_on(apart, retreat_apart_start_, params_.arm_near_m);
        if (!closing && s.position_error_m > 0.01 && in.t - best_error_t_ <= 0.5) break;
        retreat_ = false;
        restart_progress(in.t);
        break;
      }
      if (joint_move_ && !joint_path_checked_) {
        // The plan checked the path from where the arm stood; the retreat moved it since: the
        // legs from here (the arm holds until they are planned).
        if (!pending_plan_) ask_plan(PlanKind::kLegs, req, q, other, apart);
        PlanAnswer a;
        if (!plan_answered(a)) break;
        apply_plan(a);
      }
      if (joint_move_ && joint_refused_) {
        unreachable = true;
        break;
      }
      // Leg by leg; from the last one's end the servo finishes the pose.
      while (joint_move_) {
        if (!joint_step(in, q, legs_.q[leg_], desired, unreachable)) break;
        restart_progress(in.t);
        joint_move_ = ++leg_ < legs_.count;
      }
      if (joint_move_) break;
      [[fallthrough]];
    case ArmMode::kLine: {
      kinematics::ControlStep s;
      double late = 0.0;
      if (req.mode == ArmMode::kPose) {
        s = kinematics::control_step(arm, data_[side], cp, q, req.target, req.frame);
      } else {
        const double tr = in.t - line_t0_;
        // A line whose end the machine moves (the servoed approach) shifts as a whole.
        Pose ref = line_.pose(tr);
        ref.translation() += req.target.translation() - line_end_;
        s = kinematics::control_step(arm, data_[side], line_control_, q, ref, req.frame, line_.twist(tr));
        late = tr - line_.duration_s();  // < 0: the reference is still moving
      }
      desired = s.qdot;
      status_.position_error_m = s.position_error_m;
      status_.orientation_error_rad = s.orientation_error_rad;
      status_.damping = s.damping;
      status_.manipulability = s.manipulability;
      status_.error = s.error;
      status_.u = s.u;
      status_.u_opt = s.u_opt;
      const bool converged = late >= 0.0 && s.position_error_m <= req.position_tolerance_m &&
                             s.orientation_error_rad <= req.orientation_tolerance_rad;
      converged_ticks_ = converged ? converged_ticks_ + 1 : 0;
      reached = converged_ticks_ >= params_.reached_ticks;
      // Progress in metres, a radian weighted as 0.1 m: no progress for the stall time while not
      // converged means the pose is out of reach (or blocked by a limit).
      const double err = s.position_error_m + 0.1 * s.orientation_error_rad;
      note_progress(err, in.t, late < 0.0);
      const double stall_s = req.stall_s > 0.0 ? req.stall_s : params_.stall_timeout_s;
      unreachable = !reached && in.t - best_error_t_ > stall_s;
      break;
    }
    case ArmMode::kJoint:
      if (joint_refused_) {
        unreachable = true;
        break;
      }
      reached = joint_step(in, q, req.joint_target, desired, unreachable);
      break;
    case ArmMode::kTurn:
      // Braking at half the ramp's limit, so the ramped command follows the profile.
      desired = kinematics::turn_step(arm, cp, q, turn_, req.speed, 0.5 * params_.joint_accel_limit);
      reached = kinematics::turn_done(q, turn_, 2e-3);
      break;
  }
  if (params_.arm_guard_m > 0.0 && desired.squaredNorm() > 0.0) {
    // Never towards the other arm inside the guard, whatever the motion: the command is dropped
    // (the ramp brakes it within the look-ahead) and the motion ends unreachable.
    const kinematics::CentreLine ahead =
        kinematics::centre_line(arm, scratch_data_, q + desired * kGuardLookaheadS);
    const double gap_ahead = kinematics::centre_line_distance(ahead, other);
    if (gap_ahead < params_.arm_guard_m && gap_ahead < apart) {
      desired.setZero();
      reached = false;
      unreachable = true;
      ++status_.arm_guard_stops;
    }
  }
  feedback_.reached = reached;
  feedback_.unreachable = unreachable;
  out.qdot[side] = desired;
}

void ControlCore::tick(const CoreInputs& in, CoreOutputs& out) noexcept {
  // Only what nothing below sets whole: Machine::step resets out.machine, out.status is assigned
  // at the end (a whole CoreOutputs{} is a kilobyte built on the stack and copied each tick).
  out.qdot[0].setZero();
  out.qdot[1].setZero();
  out.head_velocity = 0.0;
  ++status_.ticks;
  const double dt = params_.control.period_s;
  std::uint32_t faults = 0;

  // The robot reading: finite and near the limits, else it is not believed.
  const RobotReading& r = in.robot;
  if (r.valid) {
    bool ok = !r.rejected && std::isfinite(r.head_pan) && std::isfinite(r.stamp_t);
    for (int s = 0; s < 2 && ok; ++s) {
      ok = finite(r.q[s]) && (r.q[s].array() >= arms_[s]->lower().array() - 0.05).all() &&
           (r.q[s].array() <= arms_[s]->upper().array() + 0.05).all();
    }
    if (ok) {
      last_robot_t_ = r.stamp_t;
      robot_seen_ = true;
      machine_in_.head_angle = r.head_pan;
      for (int s = 0; s < 2; ++s) {
        ArmState& a = machine_in_.arms[s];
        a.valid = true;
        a.q = r.q[s];
        // One chain per arm: the camera frame and run_arm's Jacobian reuse data_[s]'s joint frames.
        a.gripper = kinematics::forward(*arms_[s], data_[s], a.q, kinematics::ToolFrame::kGripper);
        a.camera = kinematics::forward(*arms_[s], data_[s], a.q, kinematics::ToolFrame::kCamera);
        camera_history_[s][history_next_] = a.camera;
      }
      const bool in_order =
          history_filled_ > 0 && r.stamp_t >= history_t_[(history_next_ + kHistory - 1) % kHistory];
      history_ordered_ = in_order ? std::min(history_ordered_ + 1, kHistory) : 1;
      history_filled_ = std::min(history_filled_ + 1, kHistory);
      history_t_[history_next_] = r.stamp_t;
      head_history_pan_[history_next_] = r.head_pan;
      history_next_ = (history_next_ + 1) % kHistory;
    } else {
      faults |= Faults::kBadRobotReading;
    }
  }
  if (!robot_seen_ || in.t - last_robot_t_ > params_.robot_state_timeout_s) faults |= Faults::kRobotSilent;
  if (in.overrun_fault) faults |= Faults::kOverruns;
  if (nonfinite_last_tick_) faults |= Faults::kNonFiniteCommand;  // reported into the machine once
  nonfinite_last_tick_ = false;

  // Vision: the newest result of each camera from a good frame, stale ones marked as such.
  for (int c = 0; c < kCameras; ++c) {
    const CameraObservation& o = in.cameras[c];
    if (o.seq != usable_[c].seq && (o.frame_ok || o.seq < usable_[c].seq)) usable_[c] = o;
  }
  machine_in_.t = in.t;
  const CameraObservation& h = usable_[static_cast<int>(CameraId::kHead)];
  HeadView& hv = machine_in_.head;
  const double head_age = in.t - h.capture_t;
  hv.seq = h.seq;
  hv.fresh = h.seq > 0 && h.frame_ok && head_age <= params_.max_measurement_age_s && head_age >= -0.05;
  hv.lit_sets = hv.fresh ? h.lit_sets : 0;
  hv.in_roi = hv.fresh && h.in_roi;
  // The set's direction: its pixel's ray through the head camera at the pan of the capture time
  // (Baxter's head camera is mounted upside down: image right is the robot's left). Only with a
  // set in view, the one case anything reads it: the arm steps skip the head's pose and atan2.
  hv.bearing_rad = 0.0;
  if (hv.lit_sets > 0) {
    const Eigen::Vector2d xy = params_.head_camera.normalize({h.centre_u_px, h.centre_v_px});
    const Eigen::Vector3d ray_cam(xy.x(), xy.y(), 1.0);
    const Eigen::Vector3d ray = head_->camera_pose(head_pan_at(h.capture_t)).linear() * ray_cam;
    hv.bearing_rad = std::atan2(ray.y(), ray.x());
  }
  hv.has_position = hv.lit_sets == 1 && h.has_pose && h.p_cam.allFinite() && h.p_cam.z() > 0.0;
  if (hv.has_position) hv.p_base = head_->camera_pose(head_pan_at(h.capture_t)) * h.p_cam;
  machine_in_.hands[0] = hand_view(0, usable_[static_cast<int>(CameraId::kLeftHand)], in.t);
  machine_in_.hands[1] = hand_view(1, usable_[static_cast<int>(CameraId::kRightHand)], in.t);
  machine_in_.motion = feedback_;
  machine_in_.faults = faults;
  machine_in_.arms_apart_m = machine_in_.arms[0].valid && machine_in_.arms[1].valid
                                 ? kinematics::centre_line_distance(centre_line_now(0), centre_line_now(1))
                                 : std::numeric_limits<double>::infinity();
  // Its 400 bytes of jobs only when there is a command: the machine reads nothing else of a kNone.
  machine_in_.command.kind = in.command.kind;
  if (in.command.kind != CommandKind::kNone) machine_in_.command = in.command;

  collect_reach();  // an answer that came from another thread since the last tick
  machine_.step(machine_in_, out.machine);
  machine_in_.reach = {};
  if (out.machine.reach.ask) {
    // Answered into the next tick's inputs at the soonest (the machine waits for it).
    const int s = static_cast<int>(out.machine.reach.side);
    reach_plan_.id = ++plan_serial_;
    reach_plan_.kind = PlanKind::kReach;
    reach_plan_.side = out.machine.reach.side;
    reach_plan_.q = machine_in_.arms[s].q;
    reach_plan_.reach = out.machine.reach;
    pending_reach_ = true;
    reach_posted_ = false;
  }
  collect_reach();

  // The requested motion; the other arm holds.
  const ArmRequest& req = out.machine.arm;
  const bool may_move = faults == 0 && machine_.state() != State::kFault;
  if (may_move) run_arm(in, req, out);
  if (in.missed_periods > 0) {
    // A missed deadline: this tick's command is stale in time. Ramp toward zero instead.
    out.qdot[0].setZero();
    out.qdot[1].setZero();
    ++status_.held_for_missed_period;
  }

  // Ramp (acceleration limit, direction of the change kept), then position and velocity limits.
  for (int s = 0; s < 2; ++s) {
    JointVector cmd = out.qdot[s];
    if (!finite(cmd)) {
      cmd.setZero();
      faults |= Faults::kNonFiniteCommand;
      nonfinite_last_tick_ = true;
    }
    const JointVector delta = cmd - last_qdot_[s];
    const double max_step = params_.joint_accel_limit * dt;
    const double worst = delta.cwiseAbs().maxCoeff();
    if (worst > max_step) cmd = last_qdot_[s] + delta * (max_step / worst);
    if (machine_in_.arms[s].valid) {
      const JointVector& q = machine_in_.arms[s].q;
      cmd = kinematics::limit_joint_velocity(*arms_[s], params_.control, q, cmd, params_.joint_accel_limit);
      // A joint the arm's lag carried into the margin is braked at the ramp, not stopped dead,
      // as long as the period's motion stays inside the hard limit: the margin is there for it.
      for (int i = 0; i < kinematics::kArmJoints; ++i) {
        const double floor = std::abs(last_qdot_[s][i]) - max_step;
        if (floor <= 0.0 || std::abs(cmd[i]) >= floor || cmd[i] * last_qdot_[s][i] < 0.0) continue;
        const double v = std::copysign(floor, last_qdot_[s][i]);
        const double next = q[i] + v * dt;
        if (next <= arms_[s]->upper()[i] && next >= arms_[s]->lower()[i]) cmd[i] = v;
      }
    }
    if (!finite(cmd) || !machine_in_.arms[s].valid) cmd.setZero();
    out.qdot[s] = cmd;
    last_qdot_[s] = cmd;
  }

  // The head: a rate-limited pan toward the machine's target, held on faults.
  if (may_move && out.machine.head.move && in.missed_periods == 0) {
    const auto hc = kinematics::head_pan_step(*head_, machine_in_.head_angle, out.machine.head.target_rad,
                                              out.machine.head.speed_rad_s, dt);
    out.head_velocity = std::isfinite(hc.velocity_rad_s) ? hc.velocity_rad_s : 0.0;
  }
  last_head_velocity_ = out.head_velocity;

  status_.state = machine_.state();
  status_.phase = machine_.phase();
  status_.reason = machine_.last_reason();
  status_.stale_hold = machine_.holding_for_stale_data();
  if (status_.stale_hold) ++status_.stale_ticks;
  // The active hand camera is watched from the moment it becomes the one the step needs: a camera
  // that was not needed until now (the other arm's, before step 2) has not been silent.
  const int watched = machine_.has_job() && paper_step(machine_.state()) >= 2
                          ? 1 + static_cast<int>(machine_.active_arm())
                          : -1;
  if (watched != watched_camera_) {
    watched_camera_ = watched;
    watched_since_t_ = in.t;
  }
  const bool active_cam_silent =
      watched >= 0 && in.t - std::max(usable_[watched].capture_t, watched_since_t_) > params_.vision_down_s;
  status_.faults = faults | (active_cam_silent ? Faults::kVisionDown : 0u);
  out.status = status_;
}

}  // namespace fsm
