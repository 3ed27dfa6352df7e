#include "sim/scene_family.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "arm_posture.hpp"
#include "kinematics/arm.hpp"
#include "kinematics/arm_clearance.hpp"

namespace sim {

namespace {

// Two draws in one call's arguments are evaluated in an order the compiler picks (gcc: the last
// first; clang: the first first), so a seed drew another family member under clang (found
// building with clang for ASan): such draws are made one by one, in gcc's order, so every seed
// keeps the scene it had.
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed * 0x9E3779B97F4A7C15ULL + 0x2545F4914F6CDD1DULL) {}
  double in(const Interval& i) { return i.lo + (i.hi - i.lo) * unit(); }
  double in(double lo, double hi) { return lo + (hi - lo) * unit(); }
  int in(const IntInterval& i) {
    return i.lo + static_cast<int>(std::floor(unit() * (i.hi - i.lo + 1) * 0.999999));
  }
  double normal() { return std::normal_distribution<double>(0.0, 1.0)(rng_); }
  double unit() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }

 private:
  std::mt19937_64 rng_;
};

// Panel frame facing the robot from azimuth `az`, turned by `yaw` about z: z out of the face
// (towards the robot), y up, x = y cross z.
Eigen::Isometry3d panel_frame(double az, double distance, double height, double yaw) {
  const Eigen::Vector3d z =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(-std::cos(az), -std::sin(az), 0.0);
  const Eigen::Vector3d y = Eigen::Vector3d::UnitZ();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = y.cross(z);
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = Eigen::Vector3d(distance * std::cos(az), distance * std::sin(az), height);
  return T;
}

double outer_radius(const Valve& v) {
  return v.rim_radius + 0.5 * v.rim_thickness;
}

// Both arms' centre lines at the scene's start posture (the right arm mirrored).
std::array<kinematics::CentreLine, 2> arms_at_rest(const kinematics::RobotDescription& robot,
                                                   const Scene& s) {
  std::array<kinematics::CentreLine, 2> lines;
  for (const kinematics::Side side : {kinematics::Side::kLeft, kinematics::Side::kRight}) {
    const kinematics::Arm arm(robot.arm(side));
    kinematics::ArmData data;
    lines[static_cast<int>(side)] =
        kinematics::centre_line(arm, data, detail::posture_for(s.robot.start_q, side));
  }
  return lines;
}

// A panel (its face, the wheels up to `depth` in front of it, and all behind it) keeps
// `clearance` from the arms at rest: a robot does not stand with an arm through a panel, nor
// with a hand behind one, which its first move towards the valve would sweep across the edge.
bool clear_of_arms(const Panel& p, const std::array<kinematics::CentreLine, 2>& arms, double depth,
                   double clearance) {
  const Eigen::Isometry3d T_panel_base = p.T_base_panel.inverse();
  for (const kinematics::CentreLine& line : arms) {
    for (std::size_t k = 0; k + 1 < line.size(); ++k) {
      for (int i = 0; i <= 20; ++i) {
        const Eigen::Vector3d x = T_panel_base * (line[k] + (line[k + 1] - line[k]) * (i / 20.0));
        if (std::abs(x.x()) < 0.5 * p.width + clearance && std::abs(x.y()) < 0.5 * p.height + clearance &&
            x.z() < depth + clearance) {
          return false;
        }
      }
    }
  }
  return true;
}

// Panels in an arc, their edges apart by the gap and clear of the arms at rest (rejection
// sampling, bounded).
std::vector<Panel> draw_panels(const SceneFamily& f, const std::array<kinematics::CentreLine, 2>& arms,
                               Draw& d) {
  const Panel looks = f.base.panels.empty() ? Panel{} : f.base.panels.front();
  const int count = d.in(f.panel_count);
  std::vector<Panel> panels;
  for (int tries = 0; static_cast<int>(panels.size()) < count && tries < 200; ++tries) {
    Panel p;
    // In gcc's order, the last first (Draw says why).
    const double yaw = d.in(f.panel_yaw), height = d.in(f.panel_height), distance = d.in(f.panel_distance),
                 azimuth = d.in(f.panel_azimuth);
    p.T_base_panel = panel_frame(azimuth, distance, height, yaw);
    p.width = f.panel_size.x();
    p.height = f.panel_size.y();
    p.bgr = looks.bgr;
    bool apart = true;
    for (const Panel& q : panels) {
      const Eigen::Vector2d a = p.T_base_panel.translation().head<2>(),
                            b = q.T_base_panel.translation().head<2>();
      apart = apart && (a - b).norm() >= 0.5 * (p.width + q.width) + f.panel_gap_m;
    }
    const double depth = 0.2;  // wheels, standoff and rim, stand this far off the face at most
    if (apart && clear_of_arms(p, arms, depth, f.base.robot.arm_radius + 0.05)) panels.push_back(p);
  }
  // Left to right as seen by the robot (named so once the task check has kept its valves).
  std::sort(panels.begin(), panels.end(), [](const Panel& a, const Panel& b) {
    return std::atan2(a.T_base_panel.translation().y(), a.T_base_panel.translation().x()) >
           std::atan2(b.T_base_panel.translation().y(), b.T_base_panel.translation().x());
  });
  return panels;
}

void draw_valves(const SceneFamily& f, const LedSpec& leds, Panel& panel, Draw& d) {
  const Valve wheel = f.base.panels.empty() || f.base.panels.front().valves.empty()
                          ? Valve{}
                          : f.base.panels.front().valves.front();
  const int count = d.in(f.valves_per_panel);
  const double r = outer_radius(wheel) + 0.02;
  for (int tries = 0; static_cast<int>(panel.valves.size()) < count && tries < 200; ++tries) {
    Valve v = wheel;
    const double at_y = d.in(-0.5 * panel.height + r, 0.5 * panel.height - r);
    v.at_panel = Eigen::Vector2d(d.in(-0.5 * panel.width + r, 0.5 * panel.width - r), at_y);
    bool apart = true;
    for (const Valve& o : panel.valves)
      apart = apart && (o.at_panel - v.at_panel).norm() >= f.valve_spacing_m;
    if (!apart) continue;
    const double tilt_y = d.in(f.valve_tilt);
    v.tilt = Eigen::Vector2d(d.in(f.valve_tilt), tilt_y);
    v.spoke_count = d.in(f.spoke_count);
    v.spoke_angle0 = d.in(0.0, 2.0 * M_PI / v.spoke_count);
    // A steep wheel's rim must stay clear of the face.
    const double c = std::cos(v.tilt.x()) * std::cos(v.tilt.y());
    v.standoff = std::max(v.standoff, outer_radius(v) * std::sqrt(1.0 - c * c) + 0.015);
    v.name = std::string(1, static_cast<char>('a' + panel.valves.size()));
    const auto nominal = nominal_leds(v, leds);
    for (int k = 0; k < 4; ++k) {
      const double err_y = leds.placement_error * d.normal();
      v.leds[k] = nominal[k] + Eigen::Vector3d(leds.placement_error * d.normal(), err_y, 0.0);
    }
    panel.valves.push_back(v);
  }
}

void draw_distractors(const SceneFamily& f, Scene& s, Draw& d) {
  const int lamps = d.in(f.lamps);
  for (int i = 0; i < lamps; ++i) {
    DistractorLight l;
    const double az = d.in(-1.4, 1.4);
    const double range = d.in(1.0, 1.8);
    l.p_base = Eigen::Vector3d(range * std::cos(az), range * std::sin(az), d.in(0.2, 1.2));
    l.radius = d.in(0.015, 0.06);
    l.bgr = d.unit() < 0.5 ? Eigen::Vector3d(220.0, 240.0, 255.0) : s.leds.bgr;
    l.intensity = d.in(1.5, 4.0);
    s.lights.push_back(l);
  }
  if (s.panels.empty()) return;
  const int lights = d.in(f.panel_lights);
  for (int i = 0; i < lights; ++i) {
    const int p =
        std::min(static_cast<int>(d.unit() * s.panels.size()), static_cast<int>(s.panels.size()) - 1);
    const Panel& panel = s.panels[p];
    // Somewhere on the face, off every wheel.
    for (int tries = 0; tries < 50; ++tries) {
      const double at_y = d.in(-0.48, 0.48) * panel.height;
      const Eigen::Vector2d at(d.in(-0.48, 0.48) * panel.width, at_y);
      bool clear = true;
      for (const Valve& v : panel.valves) clear = clear && (v.at_panel - at).norm() > outer_radius(v) + 0.03;
      if (!clear) continue;
      DistractorLight l;
      l.p_base = panel.T_base_panel * Eigen::Vector3d(at.x(), at.y(), 0.005);
      l.radius = d.in(0.003, 0.008);
      l.bgr = s.leds.bgr;
      l.intensity = d.in(0.8, 2.0);
      s.lights.push_back(l);
      break;
    }
  }
  const int streaks = d.in(f.glare_streaks);
  for (int i = 0; i < streaks; ++i) {
    const int p =
        std::min(static_cast<int>(d.unit() * s.panels.size()), static_cast<int>(s.panels.size()) - 1);
    const Panel& panel = s.panels[p];
    if (panel.valves.empty()) continue;
    const int v =
        std::min(static_cast<int>(d.unit() * panel.valves.size()), static_cast<int>(panel.valves.size()) - 1);
    Reflection g;
    g.panel = p;
    const double a = d.in(0.0, 2.0 * M_PI), r = d.in(0.07, 0.12);
    g.at_panel = panel.valves[v].at_panel + r * Eigen::Vector2d(std::cos(a), std::sin(a));
    g.radius = d.in(0.01, 0.03);
    g.elongation = d.in(1.0, 6.0);
    g.angle = d.in(-M_PI, M_PI);
    g.intensity = d.in(0.6, 1.0);
    s.reflections.push_back(g);
  }
}

}  // namespace

FamilyDraw draw_scene(const SceneFamily& f, const kinematics::RobotDescription& robot, std::uint64_t seed) {
  FamilyDraw out;
  TaskCheckParams check = f.check;
  check.turn_rad = f.turn_rad;
  for (int attempt = 0; attempt < 20; ++attempt) {
    Draw d(seed + 0x100000000ULL * static_cast<std::uint64_t>(attempt));
    Scene s = f.base;
    s.panels.clear();
    s.lights.clear();
    s.reflections.clear();
    s.schedule.clear();
    s.randomize = Randomization{};
    s.name = f.name;
    if (!f.led_colours.empty()) {
      const LedColour& c = f.led_colours[std::min(static_cast<std::size_t>(d.unit() * f.led_colours.size()),
                                                  f.led_colours.size() - 1)];
      s.leds.bgr = c.bgr;
      out.led_colour = c.name;
    } else {
      out.led_colour = "base";
    }
    s.leds.placement_error = d.in(f.placement_error);
    Conditions& k = s.conditions;
    k.haze = d.in(f.haze);
    k.noise_sigma = d.in(f.noise_sigma);
    k.blur_sigma_px = d.in(f.blur_sigma_px);
    k.ambient = d.in(f.ambient);
    k.exposure = d.in(f.exposure);
    const double e = d.in(f.model_error_scale);
    ModelErrors& m = s.robot.errors;
    m.joint_offset *= e;
    m.link_length *= e;
    m.camera_position *= e;
    m.camera_rotation *= e;
    m.head_pan_offset *= e;
    out.direction =
        d.unit() < 0.5 ? kinematics::Direction::kClockwise : kinematics::Direction::kCounterClockwise;

    s.panels = draw_panels(f, arms_at_rest(robot, s), d);
    for (Panel& p : s.panels) draw_valves(f, s.leds, p, d);
    // Only what the robot can do and the head can see stays.
    std::vector<std::pair<int, int>> kept;
    for (std::size_t p = 0; p < s.panels.size(); ++p) {
      Panel& panel = s.panels[p];
      std::vector<Valve> keep;
      for (const Valve& v : panel.valves) {
        ++out.drawn_valves;
        const TaskVerdict verdict =
            check_task(robot, v, panel.T_base_panel * panel_to_valve(v), out.direction, check);
        if (verdict == TaskVerdict::kUnreachable) ++out.excluded_unreachable;
        if (verdict == TaskVerdict::kUnseen) ++out.excluded_unseen;
        if (verdict == TaskVerdict::kOk) keep.push_back(v);
      }
      panel.valves = std::move(keep);
    }
    // Panels left without valves stay as obstacles and backdrops only when something survived.
    if (valve_count(s) == 0) continue;
    s.panels.erase(
        std::remove_if(s.panels.begin(), s.panels.end(), [](const Panel& p) { return p.valves.empty(); }),
        s.panels.end());
    for (std::size_t i = 0; i < s.panels.size(); ++i) s.panels[i].name = "p" + std::to_string(i + 1);
    draw_distractors(f, s, d);

    out.target = std::min(static_cast<int>(d.unit() * valve_count(s)), valve_count(s) - 1);
    OperatorCommand c;
    c.at_s = 0.0;
    c.valve = out.target;
    c.direction = out.direction;
    c.angle = f.turn_rad;
    s.schedule = {c};
    out.scene = std::move(s);
    return out;
  }
  throw std::runtime_error("scene family '" + f.name +
                           "': no drawn valve passed the task check in 20 draws of seed " +
                           std::to_string(seed));
}

}  // namespace sim
