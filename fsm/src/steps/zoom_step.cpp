// Step 3, Zoom & Centralization: the camera closes in on the wheel along its view axis to the
// distance d and centres it; meanwhile the core is asked whether this arm can align at all.
#include <cmath>

#include "steps/step_context.hpp"

namespace fsm::detail {

namespace {

/// The reach check, once the estimate has settled a little: can this arm align and turn at
/// all, and if not, can the other? Swapping now saves the zoom, the estimate and the alignment
/// of an arm that would fail at step 5. True when the other arm should take the valve.
bool other_arm_roomier(StepContext& c) noexcept {
  ZoomState& z = c.s.zoom;
  const ReachAnswer& r = c.in.reach;
  if (z.reach_check == ReachCheck::kAsk && c.in_state > c.p.reach_check_after_s) {
    ask_reach(c, c.s.side);
    z.reach_check = ReachCheck::kAskedThisArm;
  } else if (z.reach_check == ReachCheck::kAskedThisArm && r.answered) {
    // Reachable only at the limits (a wheel at the edge of this arm's space): the alignment
    // would servo long and end unreachable; the other arm may have room.
    z.reach_margin = r.reachable ? r.margin : -1.0;
    const bool roomy = r.reachable && r.margin >= c.p.reach_good_margin;
    z.reach_check = roomy ? ReachCheck::kSettled : ReachCheck::kAskedOtherArm;
    if (!roomy) ask_reach(c, other(c.s.side));
  } else if (z.reach_check == ReachCheck::kAskedOtherArm && r.answered) {
    z.reach_check = ReachCheck::kSettled;
    return r.reachable && (z.reach_margin < 0.0 || r.margin >= c.p.reach_good_margin);
  }
  return false;
}

}  // namespace

StepOutcome step_zoom(StepContext& c) noexcept {
  StepState& s = c.s;
  ZoomState& z = s.zoom;
  const MachineParams& p = c.p;
  const Inputs& in = c.in;
  const HandView& hand = c.hand;
  const bool new_hand = c.new_hand;
  if (other_arm_roomier(c)) return try_other_arm(c, Reason::kOtherArmRoomier);
  if (new_hand && valve_in_view(hand)) {
    // Closed loop: every new estimate refines the target; low-pass it against jitter.
    z.valve = z.valid ? (0.7 * z.valve + 0.3 * hand.p_base).eval() : hand.p_base;
    z.normal = z.valid ? (0.7 * z.normal + 0.3 * hand.n_base).normalized().eval() : hand.n_base;
    z.led = hand.led_base;
    z.valid = true;
  }
  if (!z.via_done && (motion_reached(c) || motion_unreachable(c))) {
    // Out on the view axis: now straight in to d along it.
    z.via_done = true;
    request(c, ArmMode::kPose, ToolFrame::kCamera, zoom_target(c), 0.0, 0.0, true);
    return stay();
  }
  request(c, ArmMode::kPose, ToolFrame::kCamera, zoom_target(c), 0.0, 0.0, false);
  const bool near_enough = hand.p_cam.norm() <= p.zoom_limit_factor * p.zoom_distance_m;
  if (motion_unreachable(c)) {
    // Short of d, but near enough to estimate from (alignment works from any view): the
    // other arm would cost a whole new search for little more accuracy.
    if (new_hand && valve_in_view(hand) && near_enough) {
      s.filter.clear();
      hold(s);
      return go_to(State::kPoseEstimation, Reason::kZoomLimited);
    }
    if (!z.plan) {
      z.plan = true;
      request(c, ArmMode::kPose, ToolFrame::kCamera, zoom_target(c), 0.0, 0.0, true);
      s.arm.plan = true;
      s.arm.joint_space = true;
      return stay();
    }
    return try_other_arm(c, Reason::kZoomUnreachable);
  }
  if (in.t - s.last_leds_t > p.occlusion_timeout_s) {
    if (!c.job.zoom_lost) {
      // Once: back to the looking pose, which saw the wheel (the zoom's pose may turn the
      // camera away where the arm cannot follow); a second loss is a lost valve.
      c.job.zoom_lost = true;
      begin_arm_search(s);
      request(c, ArmMode::kPose, ToolFrame::kCamera, s.looking, 0.0, 0.0, true);
      return go_to(State::kArmSearch, Reason::kLedsLostInZoom);
    }
    return go_to(State::kHeadSearch, Reason::kLedsLostInZoom);
  }
  if (motion_reached(c) && s.reached_t < 0.0) s.reached_t = in.t;
  if (motion_reached(c) && new_hand && valve_in_view(hand) &&
      std::hypot(hand.p_cam.x(), hand.p_cam.y()) < p.centring_tolerance_m) {
    s.filter.clear();
    hold(s);
    return go_to(State::kPoseEstimation, Reason::kCentred);
  }
  if (s.reached_t >= 0.0 && in.t - s.reached_t > kCentringSettleS && new_hand && valve_in_view(hand) &&
      near_enough) {
    // Converged within the coarse tolerance but not centred within the fine one, for good: the
    // arm holds the pose a few mm short at a limit. Estimate from here, as a zoom stopped short
    // does; waiting only ran into the step's timeout.
    s.filter.clear();
    hold(s);
    return go_to(State::kPoseEstimation, Reason::kZoomSettledOffCentre);
  }
  return stay();
}

}  // namespace fsm::detail
