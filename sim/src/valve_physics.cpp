#include "sim/valve_physics.hpp"

#include <algorithm>
#include <cmath>

#include "kinematics/arm_clearance.hpp"

namespace sim {

namespace {

// sqrt(x^2 + y^2) without std::hypot's overflow care, which these metre-scale distances do not
// need and which costs several times a sqrt in the contact search's inner loops.
inline double planar_norm(double x, double y) noexcept {
  return std::sqrt(x * x + y * y);
}

constexpr double kSlack = 1e-5;  // touching within this is not penetrating [m]
constexpr double kPanelThickness = 0.02;
constexpr double kPushSlack = 0.002;  // a push may exceed the gripper's own roll by this per step [rad]

// Minimum of f over the segment ab: a coarse scan, then golden-section refinement around the
// best sample (the distance fields used here are smooth and unimodal at that scale).
template <class F>
double min_along(const Eigen::Vector3d& a, const Eigen::Vector3d& b, F&& f) noexcept {
  constexpr int kSamples = 24;
  int best = 0;
  double best_v = f(a);
  for (int i = 1; i <= kSamples; ++i) {
    const double v = f(a + (b - a) * (static_cast<double>(i) / kSamples));
    if (v < best_v) {
      best_v = v;
      best = i;
    }
  }
  double lo = std::max(0, best - 1) / static_cast<double>(kSamples);
  double hi = std::min(kSamples, best + 1) / static_cast<double>(kSamples);
  constexpr double kPhi = 0.6180339887498949;
  for (int it = 0; it < 30; ++it) {
    const double m1 = hi - kPhi * (hi - lo), m2 = lo + kPhi * (hi - lo);
    if (f(a + (b - a) * m1) < f(a + (b - a) * m2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  return std::min(best_v, f(a + (b - a) * (0.5 * (lo + hi))));
}

// Signed distance from p to the rim torus (centre-line radius R, tube radius r) [m].
double rim_distance(const Eigen::Vector3d& p, double R, double r) noexcept {
  return planar_norm(planar_norm(p.x(), p.y()) - R, p.z()) - r;
}

// Signed distance from p to the hub-and-stem cylinder about z, z in [z0, z1].
double hub_distance(const Eigen::Vector3d& p, double radius, double z0, double z1) noexcept {
  const double dr = planar_norm(p.x(), p.y()) - radius;
  const double zc = 0.5 * (z0 + z1), hz = 0.5 * (z1 - z0);
  const double dz = std::abs(p.z() - zc) - hz;
  if (dr <= 0.0 && dz <= 0.0) return std::max(dr, dz);
  return planar_norm(std::max(dr, 0.0), std::max(dz, 0.0));
}

// Signed distance from p to the axis-aligned box centred at c with half extents h.
double box_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& c, const Eigen::Vector3d& h) noexcept {
  const Eigen::Vector3d q = (p - c).cwiseAbs() - h;
  const double outside = q.cwiseMax(0.0).norm();
  const double inside = std::min(q.maxCoeff(), 0.0);
  return outside + inside;
}

struct Spoke {
  Eigen::Vector3d p, q;
};

Spoke spoke(const Valve& v, double wheel_angle, int k) noexcept {
  const double ang = wheel_angle + v.spoke_angle0 + 2.0 * M_PI * k / v.spoke_count;
  const Eigen::Vector3d dir(std::cos(ang), std::sin(ang), 0.0);
  return {dir * v.hub_radius, dir * v.rim_radius};
}

// Deepest penetration of the two fingers into any spoke at `wheel_angle` (> 0: penetrating).
double finger_spoke_penetration(const Valve& v, const std::array<Capsule, kGripperParts>& caps,
                                double wheel_angle) noexcept {
  double worst = -1.0;
  for (int f = 0; f < 2; ++f) {
    for (int k = 0; k < v.spoke_count; ++k) {
      const Spoke s = spoke(v, wheel_angle, k);
      worst = std::max(worst, -capsule_distance(caps[f], s.p, s.q, 0.5 * v.spoke_width));
    }
  }
  return worst;
}

double wrap(double a) noexcept {
  return std::remainder(a, 2.0 * M_PI);
}

// A finger is in the wheel when its centre line crosses the level below which it can touch a
// spoke (the spoke's front face plus the finger's radius) between hub and rim.
bool finger_in_annulus(const Capsule& c, const Valve& v) noexcept {
  const double level = 0.5 * v.spoke_width + c.radius;
  if (!(c.a.z() < level && c.b.z() > level)) return false;
  const double t = (c.a.z() - level) / (c.a.z() - c.b.z());
  const Eigen::Vector3d x = c.a + (c.b - c.a) * t;
  const double rho = planar_norm(x.x(), x.y());
  return rho > v.hub_radius && rho < v.rim_radius;
}

void add(WheelTouch& w, GripperPart part, Obstacle o, double depth) noexcept {
  for (int i = 0; i < w.count; ++i) {
    if (w.contacts[i].part == part && w.contacts[i].obstacle == o) {
      w.contacts[i].depth = std::max(w.contacts[i].depth, depth);
      return;
    }
  }
  if (w.count < static_cast<int>(w.contacts.size())) w.contacts[w.count++] = {part, o, depth};
}

}  // namespace

GripperGeometry GripperGeometry::from(const kinematics::RobotDescription& robot,
                                      const RobotSim& sim) noexcept {
  GripperGeometry g;
  g.finger_thickness = robot.finger_thickness;
  g.finger_width = robot.finger_width;
  g.finger_length = sim.finger_length;
  g.palm_radius = sim.palm_radius;
  return g;
}

const char* to_string(GripperPart p) noexcept {
  switch (p) {
    case GripperPart::kLeftFinger:
      return "left finger";
    case GripperPart::kRightFinger:
      return "right finger";
    case GripperPart::kPalm:
      return "palm";
    case GripperPart::kLink:
      return "link";
  }
  return "?";
}

const char* to_string(Obstacle o) noexcept {
  switch (o) {
    case Obstacle::kRim:
      return "rim";
    case Obstacle::kSpoke:
      return "spoke";
    case Obstacle::kHub:
      return "hub";
    case Obstacle::kPanel:
      return "panel";
    case Obstacle::kOtherArm:
      return "other arm";
  }
  return "?";
}

std::array<Capsule, kGripperParts> gripper_capsules(const GripperGeometry& g,
                                                    const Eigen::Isometry3d& T) noexcept {
  const double r = 0.5 * g.finger_thickness;
  const double y = g.finger_width + r;
  std::array<Capsule, kGripperParts> c;
  c[0] = {T * Eigen::Vector3d(0.0, y, 0.0), T * Eigen::Vector3d(0.0, y, -g.finger_length), r};
  c[1] = {T * Eigen::Vector3d(0.0, -y, 0.0), T * Eigen::Vector3d(0.0, -y, -g.finger_length), r};
  // The palm sits behind the finger roots so that it only touches what the roots would.
  const double zp = -g.finger_length - g.palm_radius;
  c[2] = {T * Eigen::Vector3d(0.0, y, zp), T * Eigen::Vector3d(0.0, -y, zp), g.palm_radius};
  return c;
}

double capsule_distance(const Capsule& c, const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                        double radius) noexcept {
  return kinematics::segment_distance(c.a, c.b, p, q) - c.radius - radius;
}

WheelTouch touch_wheel(const Valve& v, const GripperGeometry& g, const Eigen::Isometry3d& T_valve_gripper,
                       double& wheel_angle, TouchState& state) noexcept {
  WheelTouch out;
  const auto caps = gripper_capsules(g, T_valve_gripper);

  // Gripper roll about the wheel axis: the fingers' spread direction projected on the wheel.
  const Eigen::Vector3d yg = T_valve_gripper.linear().col(1);
  const bool roll_defined = std::hypot(yg.x(), yg.y()) > 0.2;
  const double roll = roll_defined ? std::atan2(yg.y(), yg.x()) : 0.0;
  const double droll = (roll_defined && state.has_roll) ? wrap(roll - state.roll) : 0.0;
  state.has_roll = roll_defined;
  state.roll = roll;

  // Far from the wheel (bounding capsule of rim, hub and stem): nothing to do.
  const double reach = v.rim_radius + 0.5 * v.rim_thickness + 0.01;
  const Eigen::Vector3d stem0(0.0, 0.0, -v.standoff), stem1(0.0, 0.0, v.hub_front);
  bool near = false;
  for (const Capsule& c : caps) near = near || capsule_distance(c, stem0, stem1, reach) < 0.0;
  if (!near) {
    state.fingers_inside = false;
    return out;
  }

  // Spokes first. The wheel turns freely, so a finger inside the wheel that presses a spoke
  // sideways (by rolling, or drifting while it rests against it) pushes the wheel round by the
  // least angle that clears it. A push larger than the step's roll plus a small slack cannot
  // come from a continuous sideways press: it is a finger landing on the spoke, a collision,
  // and the gripper is jammed (no pushing) until it has left the wheel.
  const double pen = finger_spoke_penetration(v, caps, wheel_angle);
  // A jammed finger stays jammed until the gripper has left the wheel: a real one would be stuck.
  if (pen <= kSlack && !state.fingers_inside) state.spoke_jammed = false;
  if (pen > kSlack) {
    bool pushed = false;
    if (state.fingers_inside && !state.spoke_jammed) {
      const double span = std::abs(droll) + kPushSlack;
      const double first = droll >= 0.0 ? 1.0 : -1.0;
      double best = 0.0;
      for (double dir : {first, -first}) {
        if (finger_spoke_penetration(v, caps, wheel_angle + dir * span) > kSlack) continue;
        double lo = 0.0, hi = span;  // hi never penetrates
        for (int it = 0; it < 40; ++it) {
          const double mid = 0.5 * (lo + hi);
          (finger_spoke_penetration(v, caps, wheel_angle + dir * mid) <= kSlack ? hi : lo) = mid;
        }
        if (!pushed || hi < std::abs(best)) best = dir * hi;
        pushed = true;
      }
      if (pushed) {
        wheel_angle = wrap(wheel_angle + best);
        out.pushed = best;
      }
    }
    if (!pushed) {
      state.spoke_jammed = true;
      for (int f = 0; f < 2; ++f) {
        for (int k = 0; k < v.spoke_count; ++k) {
          const Spoke s = spoke(v, wheel_angle, k);
          const double d = capsule_distance(caps[f], s.p, s.q, 0.5 * v.spoke_width);
          if (d < -kSlack) add(out, static_cast<GripperPart>(f), Obstacle::kSpoke, -d);
        }
      }
    }
  }
  for (int k = 0; k < v.spoke_count; ++k) {
    const Spoke s = spoke(v, wheel_angle, k);
    const double d = capsule_distance(caps[2], s.p, s.q, 0.5 * v.spoke_width);
    if (d < -kSlack) add(out, GripperPart::kPalm, Obstacle::kSpoke, -d);
  }

  for (int i = 0; i < kGripperParts; ++i) {
    const Capsule& c = caps[i];
    const double d_rim = min_along(c.a, c.b,
                                   [&](const Eigen::Vector3d& p) {
                                     return rim_distance(p, v.rim_radius, 0.5 * v.rim_thickness);
                                   }) -
                         c.radius;
    if (d_rim < -kSlack) add(out, static_cast<GripperPart>(i), Obstacle::kRim, -d_rim);
    const double d_hub = min_along(c.a, c.b,
                                   [&](const Eigen::Vector3d& p) {
                                     return hub_distance(p, v.hub_radius, -v.standoff, v.hub_front);
                                   }) -
                         c.radius;
    if (d_hub < -kSlack) add(out, static_cast<GripperPart>(i), Obstacle::kHub, -d_hub);
  }

  state.fingers_inside = finger_in_annulus(caps[0], v) && finger_in_annulus(caps[1], v);
  out.fingers_inside = state.fingers_inside;
  return out;
}

int touch_panel(const Panel& panel, const GripperGeometry& g, const Eigen::Isometry3d& T_panel_gripper,
                std::array<Contact, kGripperParts>& out) noexcept {
  const auto caps = gripper_capsules(g, T_panel_gripper);
  const Eigen::Vector3d centre(0.0, 0.0, -0.5 * kPanelThickness);
  const Eigen::Vector3d half(0.5 * panel.width, 0.5 * panel.height, 0.5 * kPanelThickness);
  int n = 0;
  for (int i = 0; i < kGripperParts; ++i) {
    const Capsule& c = caps[i];
    // Cheap reject: the capsule's bounding box misses the slab's.
    const Eigen::Vector3d lo = c.a.cwiseMin(c.b).array() - c.radius,
                          hi = c.a.cwiseMax(c.b).array() + c.radius;
    if ((lo.array() > (centre + half).array()).any() || (hi.array() < (centre - half).array()).any())
      continue;
    const double d =
        min_along(c.a, c.b, [&](const Eigen::Vector3d& p) { return box_distance(p, centre, half); }) -
        c.radius;
    if (d < -kSlack) out[n++] = {static_cast<GripperPart>(i), Obstacle::kPanel, -d};
  }
  return n;
}

}  // namespace sim
