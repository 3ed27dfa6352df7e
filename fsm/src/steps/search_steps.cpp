// Steps 1 and 2: the head sweeps for a lit valve, then the arm on its side goes to look at it
// (once the other arm is out of its way).
#include <cmath>

#include "steps/step_context.hpp"

namespace fsm::detail {

namespace {

// Where step 2 looks from: the paper's p_l on the bearing while it sees the head's fix on the
// valve from about the looking distance near its view axis; else towards that fix.
Pose looking_pose_for(const StepState& s, const MachineParams& p) noexcept {
  const Pose paper = looking_pose(s.theta, p.looking_radius_m, p.looking_height_m, p.looking_pitch_rad);
  if (!s.head_located || p.looking_distance_m <= 0.0) return paper;
  const Eigen::Vector3d v = paper.inverse() * s.head_valve;  // in the camera frame, z along the view
  const double off_axis = std::atan2(v.head<2>().norm(), v.z());
  if (v.z() > 0.0 && v.norm() >= 0.6 * p.looking_distance_m && v.norm() <= 1.5 * p.looking_distance_m &&
      off_axis <= p.looking_off_axis_rad) {
    return paper;
  }
  return looking_pose_towards(s.theta, s.head_valve, p.looking_distance_m, p.looking_radius_m,
                              p.looking_height_m - p.looking_height_range_m,
                              p.looking_height_m + p.looking_height_range_m, p.looking_pitch_rad);
}

// The lit valve was not found: the job fails, the next (if any) starts.
StepOutcome not_found(StepContext& c) noexcept {
  c.out.head = {true, c.in.head_angle, 0.0};
  const StepOutcome then =
      c.jobs_waiting ? next_job(State::kHeadSearch) : go_to(State::kIdle, Reason::kNotFound);
  return finish_job(false, Reason::kNotFound, then);
}

}  // namespace

StepOutcome step_idle(StepContext& c) noexcept {
  hold(c.s);
  if (c.jobs_waiting) return next_job(State::kHeadSearch);
  return stay();
}

StepOutcome step_head_search(StepContext& c) noexcept {
  StepState& s = c.s;
  const MachineParams& p = c.p;
  const Inputs& in = c.in;
  hold(s);
  const HeadView& h = in.head;
  // However the head was turned about (after sets that never came into R), the search ends when
  // the full sweeps, and a leg more, would have taken.
  if (p.not_found_sweeps > 0 && p.head_speed_rad_s > 0.0 &&
      c.in_state >
          (p.not_found_sweeps + 1) * (p.head_sweep_max_rad - p.head_sweep_min_rad) / p.head_speed_rad_s) {
    return not_found(c);
  }
  if (!h.fresh) {
    // Never sweep on, or stop, on stale data: hold the head where it is.
    c.out.head = {true, in.head_angle, 0.0};
    return stay();
  }
  if (h.lit_sets > 1) {
    // A1 broken: refuse to guess which valve is meant; hold and report.
    if (!s.multiple_lit) c.out.notice = Reason::kMultipleLitValves;
    s.multiple_lit = true;
    c.out.head = {true, in.head_angle, 0.0};
    return stay();
  }
  s.multiple_lit = false;
  if (h.lit_sets == 1 && h.in_roi) {
    s.theta = h.bearing_rad;
    s.head_located = h.has_position;
    s.head_valve = h.p_base;
    c.job.tried_other_arm = false;
    c.out.head = {true, in.head_angle, 0.0};
    return start_arm_search(c, valve_side(s), Reason::kValveFoundInRoi, false);
  }
  // A set in view outside R: turn towards it rather than on the way the sweep goes (seconds
  // saved when the last job left the head facing the other panel).
  if (h.lit_sets == 1 && h.bearing_rad > p.head_sweep_min_rad && h.bearing_rad < p.head_sweep_max_rad) {
    s.head_direction = h.bearing_rad > in.head_angle ? 1.0 : -1.0;
  }
  // Sweep back and forth over the configured range (the paper: pi to -pi and back).
  const double target = s.head_direction > 0 ? p.head_sweep_max_rad : p.head_sweep_min_rad;
  if (std::abs(in.head_angle - target) < 0.01) {
    const int end = s.head_direction > 0 ? 1 : -1;
    if (s.sweep.last_end == -end) ++s.sweep.full_sweeps;
    s.sweep.last_end = end;
    s.head_direction = -s.head_direction;
    // Every bearing of the range seen that often with nothing lit in R: the job fails rather
    // than sweep on until the operator gives up.
    if (s.sweep.full_sweeps >= p.not_found_sweeps) return not_found(c);
  }
  c.out.head = {true, s.head_direction > 0 ? p.head_sweep_max_rad : p.head_sweep_min_rad, p.head_speed_rad_s};
  return stay();
}

StepOutcome try_other_arm(StepContext& c, Reason why) noexcept {
  if (!c.job.tried_other_arm) {
    c.job.tried_other_arm = true;
    c.job.zoom_lost = false;  // that arm's own zoom gets its own second chance
    // The arm swapped in stands where its own last job left it, often at a looking pose on its own
    // side: the servo's way across to the other panel passes near the wrist's singularity, where
    // the damped law bounced and ran s1 and e0 into their limits.
    return start_arm_search(c, other(c.s.side), why, true);
  }
  return abort_job(c, no_arm_left(why), c.job.inside_wheel);
}

StepOutcome start_arm_search(StepContext& c, Side side, Reason why, bool joint_space) noexcept {
  StepState& s = c.s;
  JobContext& job = c.job;
  const Side o = other(side);
  const bool across = valve_side(s) != side;
  // Across, the arm works where the other rests; on its own side, only an arm that worked across
  // still stands there.
  if (across ? !s.park.parked[idx(o)] : s.park.worked_across[idx(o)]) {
    // The arm that was working, swapped out from step 3 on (zoom, alignment, after a retract),
    // may have its hand near the wheel: it backs out along its own axis before any joint-space
    // swing. One at a looking pose or at rest does not.
    const bool near_wheel = s.side == o && c.state != State::kArmSearch && c.state != State::kHeadSearch;
    // An arm still at the posture step 5 began from (its plan found no way) has no way to retrace:
    // going back there after backing out would take it towards the wheel again.
    if (job.has_q_back && (c.in.arms[idx(o)].q - job.q_back).cwiseAbs().maxCoeff() < kAtPostureRad)
      job.has_q_back = false;
    s.park.phase = near_wheel       ? ParkPhase::kBackOut
                   : job.has_q_back ? ParkPhase::kJointWayBack
                                    : ParkPhase::kFold;
    s.side = o;
    s.park.next_side = side;
    s.park.then_joint_space = joint_space;
    (void)request_park(c, true);  // the first phase's motion: never at the posture yet
    return go_to(State::kPark, why);
  }
  s.side = side;
  job.has_q_back = false;  // a posture of step 5, of the arm that worked before, if any
  s.looking = looking_pose_for(s, c.p);
  begin_arm_search(s);
  s.search.plan_looking = joint_space;
  request_looking(c, true);
  return go_to(State::kArmSearch, why);
}

StepOutcome step_arm_search(StepContext& c) noexcept {
  StepState& s = c.s;
  const MachineParams& p = c.p;
  const Inputs& in = c.in;
  const HandView& hand = c.hand;
  const bool new_hand = c.new_hand;
  SearchState& search = s.search;
  if (search.retreat == Retreat::kUndecided) {
    const ArmState& a = in.arms[idx(s.side)];
    const Eigen::Vector3d cam = a.camera.translation();
    const double radius = std::hypot(cam.x(), cam.y());
    search.retreat = Retreat::kDone;
    if (a.valid && radius > p.looking_radius_m + p.retreat_beyond_m) {
      search.retreat = Retreat::kGoing;
      Pose pose = a.camera;
      pose.translation() << cam.x() * p.looking_radius_m / radius, cam.y() * p.looking_radius_m / radius,
          p.looking_height_m;
      request(c, ArmMode::kPose, ToolFrame::kCamera, pose, 0.0, 0.0, true);
      return stay();
    }
    request_looking(c, true);
  }
  if (search.retreat == Retreat::kGoing) {
    if (!motion_reached(c) && !motion_unreachable(c)) return stay();
    search.retreat = Retreat::kDone;
    request_looking(c, true);
    return stay();
  }
  // Nothing seen from the looking pose for a while: look again from beside it (glare on the
  // panel or a spoke in front of an LED shifts against the wheel, which stands off the panel).
  if (s.reached_t >= 0.0 && search.shift < kSearchShifts && in.t - s.reached_t > p.search_shift_s &&
      !(new_hand && valve_in_view(hand))) {
    ++search.shift;
    request_looking(c, true);
    return stay();
  }
  request_looking(c, false);
  // Short of the looking pose but the valve in view is as good: the camera only has to see.
  if (motion_unreachable(c) && !(new_hand && valve_in_view(hand))) {
    if (!search.plan_looking) {
      // Stalled on the servo's own way: once more, in joint space to an IK posture.
      search.plan_looking = true;
      request_looking(c, true);
      return stay();
    }
    return try_other_arm(c, Reason::kLookingPoseUnreachable);
  }
  if ((motion_reached(c) || motion_unreachable(c)) && s.reached_t < 0.0) s.reached_t = in.t;
  if (hand.lit_sets > 1 && hand.fresh) {
    if (!s.multiple_lit) c.out.notice = Reason::kMultipleLitValves;
    s.multiple_lit = true;
  }
  if (s.reached_t >= 0.0 && new_hand && valve_in_view(hand)) {
    ZoomState& z = s.zoom;
    s.multiple_lit = false;
    z.valve = hand.p_base;
    z.normal = hand.n_base;
    z.led = hand.led_base;
    z.seen_from = in.arms[idx(s.side)].camera.translation();
    z.valid = true;
    if (c.job.zoom_lost && hand.p_cam.norm() <= p.zoom_limit_factor * p.zoom_distance_m) {
      // This arm's zoom lost the wheel once: estimate from here, where it sees it near enough.
      s.filter.clear();
      hold(s);
      return go_to(State::kPoseEstimation, Reason::kSeenNearEnough);
    }
    // An arm already swapped is not swapped back.
    z.reach_check = c.job.tried_other_arm ? ReachCheck::kSettled : ReachCheck::kAsk;
    z.via_done = p.zoom_via_m <= 0.0;
    z.plan = false;
    request(c, ArmMode::kPose, ToolFrame::kCamera, zoom_target(c), 0.0, 0.0, true);
    return go_to(State::kZoom, Reason::kLedsFound);
  }
  if (s.reached_t >= 0.0 && in.t - s.reached_t > p.occlusion_timeout_s) {
    if (++c.job.search_attempts >= p.max_search_attempts)
      return abort_job(c, Reason::kSearchAttemptsExhausted, false);
    return go_to(State::kHeadSearch, Reason::kNothingSeenAtLookingPose);
  }
  return stay();
}

}  // namespace fsm::detail
