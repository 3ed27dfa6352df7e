#include "sim/world.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "arm_posture.hpp"
#include "kinematics/arm_clearance.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "sim/model_errors.hpp"

namespace sim {

namespace {

constexpr std::size_t kMaxCollisions = 4096;

}  // namespace

const char* to_string(CameraId c) noexcept {
  switch (c) {
    case CameraId::kHead:
      return "head";
    case CameraId::kLeftHand:
      return "left_hand";
    case CameraId::kRightHand:
      return "right_hand";
  }
  return "?";
}

World::World(const kinematics::RobotDescription& nominal, const Scene& scene, std::uint64_t seed,
             const std::array<vision::CameraModel, kCameras>& cameras)
    : scene_(scene),
      truth_(perturb_description(nominal, scene.robot.errors, seed)),
      arms_{kinematics::Arm(truth_.arms[0]), kinematics::Arm(truth_.arms[1])},
      head_model_(truth_.head),
      gripper_(GripperGeometry::from(truth_, scene.robot)),
      seed_(seed),
      rng_(seed * 0x9E3779B97F4A7C15ULL + 1),
      latency_rng_(seed * 0xD1B54A32D192ED03ULL + 7),
      intrinsics_(cameras) {
  for (std::size_t p = 0; p < scene_.panels.size(); ++p) {
    for (const Valve& v : scene_.panels[p].valves) {
      FlatValve f;
      f.panel = static_cast<int>(p);
      f.valve = v;
      f.T_base_valve = scene_.panels[p].T_base_panel * panel_to_valve(v);
      f.T_valve_base = f.T_base_valve.inverse();
      valves_.push_back(f);
    }
  }
  valve_state_.assign(valves_.size(), ValveState{});
  touch_.assign(valves_.size(), {});
  valve_contact_.assign(valves_.size(), {});
  panel_contact_.assign(scene_.panels.size(), {});
  for (const Panel& p : scene_.panels) panel_inverse_.push_back(p.T_base_panel.inverse());
  reach_ = gripper_.finger_length + 2.0 * gripper_.palm_radius + gripper_.finger_width +
           gripper_.finger_thickness + 0.02;
  collisions_.reserve(kMaxCollisions);
  for (const OperatorCommand& c : scene_.schedule) {
    if (c.valve < 0 || c.valve >= valve_count()) {
      throw std::invalid_argument("sim::World: schedule names valve " + std::to_string(c.valve) + " of " +
                                  std::to_string(valve_count()));
    }
  }
  status_.assign(scene_.schedule.size(), CommandStatus{});
  events_.reserve(2 * scene_.schedule.size() + 16);

  const JointVector q0 = Eigen::Map<const JointVector>(scene_.robot.start_q.data());
  set_arm_position(Side::kLeft, q0);
  set_arm_position(Side::kRight, detail::posture_for(scene_.robot.start_q, Side::kRight));
  set_head_position(scene_.robot.start_head_pan);

  for (int c = 0; c < kCameras; ++c) renderers_[c] = std::make_unique<CameraRenderer>(intrinsics_[c]);
  render_scene_.panels.reserve(scene_.panels.size());
  render_scene_.wheels.reserve(valves_.size());
  render_scene_.leds.reserve(4 * valves_.size());
  run_operator();
}

World::~World() = default;

void World::set_arm_velocity(Side side, const JointVector& qdot) noexcept {
  Joint7& j = arm_[idx(side)];
  j.cmd = qdot.cwiseMax(-arms_[idx(side)].velocity_limit()).cwiseMin(arms_[idx(side)].velocity_limit());
  // A NaN command is refused as a stop, as a robot driver would.
  if (!j.cmd.allFinite()) j.cmd.setZero();
  j.cmd_time = time_;
}

void World::set_head_velocity(double rad_s) noexcept {
  const double lim = head_model_.velocity_limit();
  head_.cmd = std::isfinite(rad_s) ? std::clamp(rad_s, -lim, lim) : 0.0;
  head_.cmd_time = time_;
  head_.has_target = false;
}

void World::set_head_target(double pan) noexcept {
  if (!std::isfinite(pan)) return;
  head_.has_target = true;
  head_.target = std::clamp(pan, head_model_.lower(), head_model_.upper());
}

void World::set_arm_position(Side side, const JointVector& q) noexcept {
  Joint7& j = arm_[idx(side)];
  const auto& arm = arms_[idx(side)];
  j.q = q.cwiseMax(arm.lower()).cwiseMin(arm.upper());
  j.v.setZero();
  j.cmd.setZero();
  for (auto& t : touch_) t[idx(side)] = TouchState{};
  arms_touching_ = false;
}

void World::set_head_position(double pan) noexcept {
  head_.q = std::clamp(pan, head_model_.lower(), head_model_.upper());
  head_.v = head_.cmd = 0.0;
  head_.has_target = false;
}

void World::step(double dt) noexcept {
  if (!(dt > 0.0)) return;
  const double h0 = scene_.robot.internal_step_s;
  const int n = std::max(1, static_cast<int>(std::ceil(dt / h0 - 1e-9)));
  const double h = dt / n;
  for (int i = 0; i < n; ++i) substep(h);
}

void World::substep(double h) noexcept {
  time_ += h;
  integrate_arm(0, h);
  integrate_arm(1, h);
  integrate_head(h);
  touch(0);
  touch(1);
  touch_arms();
  run_operator();
}

void World::integrate_arm(int a, double h) noexcept {
  Joint7& j = arm_[a];
  const auto& arm = arms_[a];
  const bool fresh = time_ - j.cmd_time <= scene_.robot.command_timeout_s;
  const double tau = scene_.robot.actuator_lag_s;
  const double k = tau > 0.0 ? 1.0 - std::exp(-h / tau) : 1.0;
  for (int i = 0; i < 7; ++i) {
    const double cmd = fresh ? j.cmd[i] : 0.0;
    double v = j.v[i] + (cmd - j.v[i]) * k;
    v = std::clamp(v, -arm.velocity_limit()[i], arm.velocity_limit()[i]);
    double q = j.q[i] + v * h;
    // A joint at its stop stays there; the actuator cannot push through it.
    if (q <= arm.lower()[i]) {
      q = arm.lower()[i];
      v = std::max(v, 0.0);
    } else if (q >= arm.upper()[i]) {
      q = arm.upper()[i];
      v = std::min(v, 0.0);
    }
    j.q[i] = q;
    j.v[i] = v;
  }
}

void World::integrate_head(double h) noexcept {
  Joint1& j = head_;
  const double lim = head_model_.velocity_limit();
  double cmd = 0.0;
  if (j.has_target) {
    // Top speed towards the target, slowing so the lag does not overshoot it.
    const double err = j.target - j.q;
    const double tau = std::max(scene_.robot.actuator_lag_s, h);
    cmd = std::clamp(err / (2.0 * tau), -lim, lim);
  } else if (time_ - j.cmd_time <= scene_.robot.command_timeout_s) {
    cmd = j.cmd;
  }
  const double tau = scene_.robot.actuator_lag_s;
  const double k = tau > 0.0 ? 1.0 - std::exp(-h / tau) : 1.0;
  double v = std::clamp(j.v + (cmd - j.v) * k, -lim, lim);
  double q = j.q + v * h;
  if (q <= head_model_.lower()) {
    q = head_model_.lower();
    v = std::max(v, 0.0);
  } else if (q >= head_model_.upper()) {
    q = head_model_.upper();
    v = std::min(v, 0.0);
  }
  j.q = q;
  j.v = v;
}

Eigen::Isometry3d World::true_pose(Side side, kinematics::ToolFrame frame) const noexcept {
  return kinematics::forward(arms_[idx(side)], data_[idx(side)], arm_[idx(side)].q, frame);
}

double World::arm_clearance() const noexcept {
  return kinematics::centre_line_distance(kinematics::centre_line(arms_[0], data_[0], arm_[0].q),
                                          kinematics::centre_line(arms_[1], data_[1], arm_[1].q));
}

Eigen::Isometry3d World::true_camera(CameraId c) const noexcept {
  switch (c) {
    case CameraId::kHead:
      return head_model_.camera_pose(head_.q);
    case CameraId::kLeftHand:
      return true_pose(Side::kLeft, kinematics::ToolFrame::kCamera);
    case CameraId::kRightHand:
      return true_pose(Side::kRight, kinematics::ToolFrame::kCamera);
  }
  return Eigen::Isometry3d::Identity();
}

void World::record(int a, GripperPart part, Obstacle o, int panel, int valve, double depth) noexcept {
  ++collision_count_;
  if (collisions_.size() >= kMaxCollisions) return;
  Collision c;
  c.time_s = time_;
  c.side = static_cast<Side>(a);
  c.part = part;
  c.obstacle = o;
  c.panel = panel;
  c.valve = valve;
  c.depth = depth;
  collisions_.push_back(c);
}

void World::touch(int a) noexcept {
  const Eigen::Isometry3d T_base_gripper =
      kinematics::forward(arms_[a], data_[a], arm_[a].q, kinematics::ToolFrame::kGripper);
  const Eigen::Vector3d p_g = T_base_gripper.translation();
  for (std::size_t v = 0; v < valves_.size(); ++v) {
    const FlatValve& f = valves_[v];
    ValveState& vs = valve_state_[v];
    // Far away (beyond fingers, palm and wheel together): no contact, only the roll memory goes.
    if ((p_g - f.T_base_valve.translation()).norm() > reach_ + f.valve.rim_radius + f.valve.standoff) {
      touch_[v][a] = TouchState{};
      vs.fingers_inside[a] = false;
      for (int key = 0; key < kGripperParts * kObstacles; ++key)
        valve_contact_[v][a * kGripperParts * kObstacles + key] = false;
      continue;
    }
    double wheel = std::remainder(vs.angle, 2.0 * M_PI);
    const WheelTouch w = touch_wheel(f.valve, gripper_, f.T_valve_base * T_base_gripper, wheel, touch_[v][a]);
    vs.angle += w.pushed;
    vs.fingers_inside[a] = w.fingers_inside;
    // Contact onsets: a contact that persists over steps is one collision.
    std::array<bool, 2 * kGripperParts * kObstacles> now{};
    for (int i = 0; i < w.count; ++i) {
      const int key = (a * kGripperParts + static_cast<int>(w.contacts[i].part)) * kObstacles +
                      static_cast<int>(w.contacts[i].obstacle);
      now[key] = true;
      if (!valve_contact_[v][key]) {
        record(a, w.contacts[i].part, w.contacts[i].obstacle, f.panel, static_cast<int>(v),
               w.contacts[i].depth);
      }
    }
    for (int key = 0; key < 2 * kGripperParts * kObstacles; ++key) {
      if (key / (kGripperParts * kObstacles) == a) valve_contact_[v][key] = now[key];
    }
  }
  for (std::size_t p = 0; p < scene_.panels.size(); ++p) {
    const Panel& panel = scene_.panels[p];
    std::array<Contact, kGripperParts> contacts;
    const int n = touch_panel(panel, gripper_, panel_inverse_[p] * T_base_gripper, contacts);
    std::array<bool, kGripperParts> now{};
    for (int i = 0; i < n; ++i) {
      const int part = static_cast<int>(contacts[i].part);
      now[part] = true;
      if (!panel_contact_[p][a * kGripperParts + part]) {
        record(a, contacts[i].part, Obstacle::kPanel, static_cast<int>(p), -1, contacts[i].depth);
      }
    }
    for (int part = 0; part < kGripperParts; ++part) panel_contact_[p][a * kGripperParts + part] = now[part];
  }
}

void World::touch_arms() noexcept {
  const double gap = arm_clearance();
  const bool touching = gap < 2.0 * scene_.robot.arm_radius;
  if (touching && !arms_touching_) {
    const int faster = arm_[1].v.norm() > arm_[0].v.norm() ? 1 : 0;
    record(faster, GripperPart::kLink, Obstacle::kOtherArm, -1, -1, 2.0 * scene_.robot.arm_radius - gap);
  }
  arms_touching_ = touching;
}

void World::push_event(OperatorEvent::Kind kind, int command) noexcept {
  if (events_.size() >= events_.capacity()) return;
  OperatorEvent e;
  e.kind = kind;
  e.time_s = time_;
  e.command = command;
  e.what = scene_.schedule[command];
  events_.push_back(e);
}

void World::run_operator() noexcept {
  const auto& sched = scene_.schedule;
  for (std::size_t i = 0; i < sched.size(); ++i) {
    if (!status_[i].due && schedule_origin_s_ + sched[i].at_s <= time_ + 1e-12) status_[i].due = true;
  }
  if (current_ >= 0) {
    CommandStatus& s = status_[current_];
    const OperatorCommand& c = sched[current_];
    const ValveState& vs = valve_state_[c.valve];
    s.end_angle = vs.angle;
    const bool turned = std::abs((vs.angle - s.start_angle) - signed_turn(c)) <= scene_.angle_tolerance;
    const bool clear = !vs.fingers_inside[0] && !vs.fingers_inside[1];
    if (turned && clear) {
      s.done = true;
    } else if (time_ - s.lit_at_s > c.timeout_s) {
      s.timed_out = true;
    }
    if (s.done || s.timed_out) {
      s.ended_at_s = time_;
      valve_state_[c.valve].lit = false;
      push_event(s.done ? OperatorEvent::Kind::kDone : OperatorEvent::Kind::kTimedOut, current_);
      current_ = -1;
    }
  }
  if (current_ < 0) {
    // A1: one valve lit at a time; the most urgent due command next (priority, then time).
    int best = -1;
    for (std::size_t i = 0; i < sched.size(); ++i) {
      if (!status_[i].due || status_[i].lit) continue;
      if (best < 0 || sched[i].priority < sched[best].priority ||
          (sched[i].priority == sched[best].priority && sched[i].at_s < sched[best].at_s)) {
        best = static_cast<int>(i);
      }
    }
    if (best >= 0) {
      CommandStatus& s = status_[best];
      s.lit = true;
      s.lit_at_s = time_;
      s.start_angle = s.end_angle = valve_state_[sched[best].valve].angle;
      s.collisions_before = collision_count_;
      valve_state_[sched[best].valve].lit = true;
      current_ = best;
      push_event(OperatorEvent::Kind::kLit, best);
    }
  }
}

double World::draw_frame_latency() noexcept {
  const FrameLatency& l = scene_.latency;
  if (l.p95_s <= l.median_s) return l.median_s;
  // Log-normal above the floor: median m and 95th percentile p at z = 1.645.
  const double m = l.median_s - l.min_s, p = l.p95_s - l.min_s;
  const double sigma = std::log(p / m) / 1.6448536269514722;
  const double z = std::clamp(normal_latency_(latency_rng_), -6.0, 6.0);
  return l.min_s + m * std::exp(sigma * z);
}

bool World::schedule_over() const noexcept {
  if (current_ >= 0) return false;
  for (const CommandStatus& s : status_)
    if (!s.done && !s.timed_out) return false;
  return true;
}

bool World::restart_schedule() noexcept {
  if (status_.empty() || !schedule_over() || events_read_ < events_.size()) return false;
  // clear() keeps the capacity reserved for one round of events.
  events_.clear();
  events_read_ = 0;
  std::fill(status_.begin(), status_.end(), CommandStatus{});
  schedule_origin_s_ = time_;
  ++rounds_;
  return true;
}

bool World::poll_event(OperatorEvent& out) noexcept {
  if (events_read_ >= events_.size()) return false;
  out = events_[events_read_++];
  return true;
}

void World::set_valve_lit(int valve, bool lit) noexcept {
  if (valve >= 0 && valve < valve_count()) valve_state_[valve].lit = lit;
}

ArmReading World::read_arm(Side side) noexcept {
  const Joint7& j = arm_[idx(side)];
  ArmReading r;
  r.time_s = time_;
  const double s = scene_.robot.encoder_noise;
  for (int i = 0; i < 7; ++i) {
    r.position[i] = j.q[i] + s * normal_(rng_);
    r.velocity[i] = j.v[i] + 10.0 * s * normal_(rng_);
  }
  return r;
}

HeadReading World::read_head() noexcept {
  HeadReading r;
  r.time_s = time_;
  r.pan = head_.q + scene_.robot.encoder_noise * normal_(rng_);
  r.pan_velocity = head_.v + 10.0 * scene_.robot.encoder_noise * normal_(rng_);
  return r;
}

ValveTruth World::valve_truth(int v, CameraId c) const noexcept {
  const FlatValve& f = valves_[v];
  ValveTruth t;
  t.T_base_valve = f.T_base_valve;
  t.T_base_wheel = f.T_base_valve * Eigen::AngleAxisd(valve_state_[v].angle, Eigen::Vector3d::UnitZ());
  const Eigen::Isometry3d T_cam_base = true_camera(c).inverse();
  t.T_cam_wheel = T_cam_base * t.T_base_wheel;
  for (int i = 0; i < 4; ++i) {
    t.leds_base[i] = t.T_base_wheel * f.valve.leds[i];
    t.leds_cam[i] = T_cam_base * t.leds_base[i];
  }
  return t;
}

const RenderScene& World::render_scene() {
  RenderScene& rs = render_scene_;
  rs.panels.clear();
  rs.wheels.clear();
  rs.leds.clear();
  rs.lights.clear();
  rs.reflections.clear();
  for (const Panel& p : scene_.panels) {
    RenderPanel rp;
    rp.T_world_panel = p.T_base_panel;
    rp.width_m = p.width;
    rp.height_m = p.height;
    rp.bgr = p.bgr;
    rs.panels.push_back(rp);
  }
  for (std::size_t v = 0; v < valves_.size(); ++v) {
    const FlatValve& f = valves_[v];
    const double angle = valve_state_[v].angle;
    RenderWheel w;
    w.T_world_valve = f.T_base_valve;
    w.rim_radius_m = f.valve.rim_radius;
    w.rim_thickness_m = f.valve.rim_thickness;
    w.hub_radius_m = f.valve.hub_radius;
    w.spoke_count = f.valve.spoke_count;
    w.spoke_angle0_rad = f.valve.spoke_angle0 + angle;
    w.spoke_width_m = f.valve.spoke_width;
    w.bgr = f.valve.bgr;
    rs.wheels.push_back(w);
    const Eigen::Isometry3d T_base_wheel =
        f.T_base_valve * Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ());
    for (int i = 0; i < 4; ++i) {
      RenderLed led;
      led.p_world = T_base_wheel * f.valve.leds[i];
      led.normal_world = f.T_base_valve.linear().col(2);
      led.radius_m = scene_.leds.led_radius;
      led.bgr = scene_.leds.bgr;
      led.lit = valve_state_[v].lit;
      led.intensity = scene_.leds.intensity;
      rs.leds.push_back(led);
    }
  }
  for (const DistractorLight& l : scene_.lights) {
    RenderLight rl;
    rl.p_world = l.p_base;
    rl.radius_m = l.radius;
    rl.bgr = l.bgr;
    rl.intensity = l.intensity;
    rs.lights.push_back(rl);
  }
  for (const Reflection& r : scene_.reflections) {
    const Panel& p = scene_.panels[r.panel];
    RenderReflection rr;
    rr.p_world = p.T_base_panel * Eigen::Vector3d(r.at_panel.x(), r.at_panel.y(), 0.0);
    rr.normal_world = p.T_base_panel.linear().col(2);
    rr.radius_m = r.radius;
    rr.elongation = r.elongation;
    rr.angle_rad = r.angle;
    rr.bgr = r.bgr;
    rr.intensity = r.intensity;
    rs.reflections.push_back(rr);
  }
  const Conditions& c = scene_.conditions;
  rs.conditions.ambient = c.ambient;
  rs.conditions.light_dir_world = c.light_dir_base;
  rs.conditions.exposure = c.exposure;
  rs.conditions.noise_sigma = c.noise_sigma;
  rs.conditions.blur_sigma_px = c.blur_sigma_px;
  rs.conditions.haze = c.haze;
  rs.conditions.haze_bgr = c.haze_bgr;
  rs.background_bgr = c.background_bgr;
  rs.appearance = scene_.appearance;
  return rs;
}

void World::render(CameraId c, cv::Mat& out) {
  const RenderScene& rs = render_scene();
  const std::uint64_t frame_seed =
      seed_ ^ (0xA24BAED4963EE407ULL * (++frames_)) ^ static_cast<std::uint64_t>(c);
  renderers_[static_cast<int>(c)]->render(rs, true_camera(c), frame_seed, out);
}

}  // namespace sim
