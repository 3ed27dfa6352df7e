#include "daemon/config/scene/scene_loader.hpp"

#include <cmath>
#include <map>

#include "daemon/config/config_error.hpp"
#include "daemon/config/config_reader.hpp"
#include "daemon/config/yaml_node.hpp"
#include "sim/scene_check.hpp"

namespace valved {

namespace {

constexpr double kDeg = M_PI / 180.0;

// Remembers where each key was, so the scene checks (which run on the plain sim::Scene) can
// still name a line.
class Lines {
 public:
  void note(const ConfigReader& r, std::string_view key) { lines_[r.key_path(key)] = r.line_of(key); }
  void note_self(const ConfigReader& r) { lines_[r.path()] = r.line(); }
  int find(std::string key) const {
    for (;;) {
      const auto it = lines_.find(key);
      if (it != lines_.end()) return it->second;
      const auto cut = key.find_last_of(".[");
      if (cut == std::string::npos || cut == 0) return 0;
      key.resize(cut);
    }
  }

 private:
  std::map<std::string, int> lines_;
};

Eigen::Vector3d vec3(ConfigReader& r, std::string_view key, Eigen::Vector3d fallback, Range range) {
  const auto a = r.numbers<3>(key, {fallback.x(), fallback.y(), fallback.z()}, range);
  return {a[0], a[1], a[2]};
}

Eigen::Vector2d vec2(ConfigReader& r, std::string_view key, Eigen::Vector2d fallback, Range range) {
  const auto a = r.numbers<2>(key, {fallback.x(), fallback.y()}, range);
  return {a[0], a[1]};
}

Eigen::Vector3d colour(ConfigReader& r, std::string_view key, const Eigen::Vector3d& fallback) {
  return vec3(r, key, fallback, Range::closed(0.0, 255.0));
}

// Wheel geometry keys shared by the scene's `wheel:` defaults and each valve's overrides.
void read_wheel(ConfigReader& r, sim::Valve& v) {
  v.rim_radius = r.number("rim_radius", v.rim_radius, Range::open_closed(0.0, 0.5));
  v.rim_thickness = r.number("rim_thickness", v.rim_thickness, Range::open_closed(0.0, 0.1));
  v.hub_radius = r.number("hub_radius", v.hub_radius, Range::open_closed(0.0, 0.2));
  v.hub_front = r.number("hub_front", v.hub_front, Range::closed(-0.1, 0.1));
  v.spoke_count = static_cast<int>(r.integer("spoke_count", v.spoke_count, 1, 12));
  v.spoke_width = r.number("spoke_width", v.spoke_width, Range::open_closed(0.0, 0.1));
  v.standoff = r.number("standoff", v.standoff, Range::open_closed(0.0, 0.5));
  v.bgr = colour(r, "bgr", v.bgr);
}

sim::LedSpec read_leds(ConfigReader r) {
  sim::LedSpec l;
  l.radius_on_wheel = r.number("radius_on_wheel", l.radius_on_wheel, Range::open_closed(0.0, 0.5));
  l.angle0 = r.number("angle0_deg", 0.0, Range::closed(-180.0, 180.0)) * kDeg;
  l.front = r.number("front", l.front, Range::closed(-0.05, 0.05));
  l.led_radius = r.number("led_radius", l.led_radius, Range::open_closed(0.0, 0.05));
  l.bgr = colour(r, "bgr", l.bgr);
  l.intensity = r.number("intensity", l.intensity, Range::open_closed(0.0, 10.0));
  l.placement_error = r.number("placement_error", l.placement_error, Range::closed(0.0, 0.02));
  r.finish();
  return l;
}

Eigen::Isometry3d panel_pose(ConfigReader& r) {
  const Eigen::Vector3d p = vec3(r, "position", Eigen::Vector3d::Zero(), Range::closed(-3.0, 3.0));
  if (!r.has("position")) r.fail("position", "required");
  const Eigen::Vector3d n = vec3(r, "normal", Eigen::Vector3d(-1.0, 0.0, 0.0), Range::closed(-1.0, 1.0));
  const Eigen::Vector3d up_hint = vec3(r, "up", Eigen::Vector3d::UnitZ(), Range::closed(-1.0, 1.0));
  if (n.norm() < 1e-6) r.fail("normal", "must not be zero");
  const Eigen::Vector3d z = n.normalized();
  Eigen::Vector3d y = up_hint - up_hint.dot(z) * z;
  if (y.norm() < 1e-3) r.fail("up", "must not be parallel to normal");
  y.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = y.cross(z);
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = p;
  return T;
}

sim::Valve read_valve(ConfigReader r, const sim::Valve& defaults, const sim::LedSpec& leds, Lines& lines) {
  sim::Valve v = defaults;
  lines.note_self(r);
  v.name = r.string("name");
  lines.note(r, "at");
  v.at_panel = vec2(r, "at", Eigen::Vector2d::Zero(), Range::closed(-2.0, 2.0));
  lines.note(r, "tilt_deg");
  v.tilt = vec2(r, "tilt_deg", Eigen::Vector2d::Zero(), Range::closed(-80.0, 80.0)) * kDeg;
  v.spoke_angle0 = r.number("spoke_deg", 0.0, Range::closed(-360.0, 360.0)) * kDeg;
  for (const char* k : {"rim_radius", "hub_radius", "standoff"}) lines.note(r, k);
  read_wheel(r, v);
  v.leds = sim::nominal_leds(v, leds);
  // A deliberately misplaced LED set (the paper's test 18 failed on imprecise LED spacing).
  lines.note(r, "led_offsets");
  if (const YamlNode* n = r.raw("led_offsets")) {
    const std::string key = r.key_path("led_offsets");
    if (n->kind != YamlNode::Kind::kSequence || n->items.size() != 4) {
      throw ConfigError(r.file(), n->line, key, "expected four [dx, dy] offsets, one per LED");
    }
    for (int i = 0; i < 4; ++i) {
      const YamlNode& item = n->items[i];
      const std::string ik = key + "[" + std::to_string(i) + "]";
      if (item.kind != YamlNode::Kind::kSequence || item.items.size() != 2) {
        throw ConfigError(r.file(), item.line, ik, "expected [dx, dy] in metres");
      }
      for (int k = 0; k < 2; ++k) {
        v.leds[i][k] += ConfigReader::to_number(item.items[k], r.file(), ik, Range::closed(-0.1, 0.1));
      }
    }
  }
  r.finish();
  return v;
}

kinematics::Direction read_direction(ConfigReader& r, std::string_view key) {
  return r.choice(key, "cw", {"cw", "ccw"}) == "cw" ? kinematics::Direction::kClockwise
                                                    : kinematics::Direction::kCounterClockwise;
}

}  // namespace

sim::Scene load_scene(const std::string& path, const kinematics::RobotDescription& robot) {
  const YamlNode root = parse_yaml_file(path);
  ConfigReader r(root, path, "");
  Lines lines;
  sim::Scene s;
  s.name = r.string("name");

  sim::Valve wheel;
  if (auto w = r.optional_child("wheel")) {
    read_wheel(*w, wheel);
    w->finish();
  }
  lines.note(r, "leds");
  if (auto l = r.optional_child("leds")) {
    for (const char* k : {"radius_on_wheel", "angle0_deg", "front"}) lines.note(*l, k);
    s.leds = read_leds(*l);
  }

  lines.note(r, "panels");
  for (ConfigReader p : r.child_list("panels")) {
    lines.note_self(p);
    sim::Panel panel;
    panel.name = p.string("name");
    for (const sim::Panel& other : s.panels) {
      if (other.name == panel.name) p.fail("name", "panel '" + panel.name + "' is named twice");
    }
    panel.T_base_panel = panel_pose(p);
    const auto size = p.numbers<2>("size", {0.6, 0.6}, Range::open_closed(0.0, 3.0));
    panel.width = size[0];
    panel.height = size[1];
    panel.bgr = colour(p, "bgr", panel.bgr);
    for (ConfigReader v : p.child_list("valves")) {
      panel.valves.push_back(read_valve(v, wheel, s.leds, lines));
      for (std::size_t k = 0; k + 1 < panel.valves.size(); ++k) {
        if (panel.valves[k].name == panel.valves.back().name) {
          v.fail("name",
                 "valve '" + panel.valves.back().name + "' is named twice on panel '" + panel.name + "'");
        }
      }
    }
    p.finish();
    s.panels.push_back(std::move(panel));
  }

  if (r.has("lights")) {
    for (ConfigReader l : r.child_list("lights")) {
      sim::DistractorLight d;
      if (l.has("panel")) {
        // On a panel's face (an indicator lamp): at [x, y] in the panel frame.
        const std::string panel = l.string("panel");
        const sim::Panel* found = nullptr;
        for (const sim::Panel& q : s.panels) found = q.name == panel ? &q : found;
        if (found == nullptr) l.fail("panel", "no panel named '" + panel + "'");
        const Eigen::Vector2d at = vec2(l, "at", Eigen::Vector2d::Zero(), Range::closed(-3.0, 3.0));
        d.p_base = found->T_base_panel * Eigen::Vector3d(at.x(), at.y(), 0.005);
      } else {
        d.p_base = vec3(l, "position", d.p_base, Range::closed(-10.0, 10.0));
        if (!l.has("position")) l.fail("position", "required (or panel and at)");
      }
      d.radius = l.number("radius", d.radius, Range::open_closed(0.0, 1.0));
      d.bgr = colour(l, "bgr", d.bgr);
      d.intensity = l.number("intensity", d.intensity, Range::open_closed(0.0, 20.0));
      l.finish();
      s.lights.push_back(d);
    }
  }
  if (r.has("reflections")) {
    for (ConfigReader l : r.child_list("reflections")) {
      sim::Reflection f;
      const std::string panel = l.string("panel");
      f.panel = -1;
      for (std::size_t i = 0; i < s.panels.size(); ++i) {
        if (s.panels[i].name == panel) f.panel = static_cast<int>(i);
      }
      if (f.panel < 0) l.fail("panel", "no panel named '" + panel + "'");
      f.at_panel = vec2(l, "at", f.at_panel, Range::closed(-3.0, 3.0));
      f.radius = l.number("radius", f.radius, Range::open_closed(0.0, 1.0));
      f.elongation = l.number("elongation", f.elongation, Range::closed(1.0, 20.0));
      f.angle = l.number("angle_deg", 0.0, Range::closed(-180.0, 180.0)) * kDeg;
      f.bgr = colour(l, "bgr", f.bgr);
      f.intensity = l.number("intensity", f.intensity, Range::open_closed(0.0, 5.0));
      l.finish();
      s.reflections.push_back(f);
    }
  }
  if (auto c = r.optional_child("conditions")) {
    sim::Conditions& k = s.conditions;
    k.ambient = c->number("ambient", k.ambient, Range::closed(0.0, 1.0));
    k.light_dir_base = vec3(*c, "light_dir", k.light_dir_base, Range::closed(-1.0, 1.0));
    if (k.light_dir_base.norm() < 1e-6) c->fail("light_dir", "must not be zero");
    k.exposure = c->number("exposure", k.exposure, Range::open_closed(0.0, 10.0));
    k.noise_sigma = c->number("noise_sigma", k.noise_sigma, Range::closed(0.0, 64.0));
    k.blur_sigma_px = c->number("blur_sigma_px", k.blur_sigma_px, Range::closed(0.0, 20.0));
    k.haze = c->number("haze", k.haze, Range::closed(0.0, 0.99));
    k.haze_bgr = colour(*c, "haze_bgr", k.haze_bgr);
    k.background_bgr = colour(*c, "background_bgr", k.background_bgr);
    c->finish();
  }
  if (auto c = r.optional_child("appearance")) {
    sim::Appearance& k = s.appearance;
    const std::string profile =
        c->choice("halo_profile", "gaussian", {"gaussian", "exponential", "flat_top"});
    k.halo_profile = profile == "gaussian"      ? sim::HaloProfile::kGaussian
                     : profile == "exponential" ? sim::HaloProfile::kExponential
                                                : sim::HaloProfile::kFlatTop;
    k.halo_width_scale = c->number("halo_width_scale", k.halo_width_scale, Range::closed(0.1, 10.0));
    k.core_scale = c->number("core_scale", k.core_scale, Range::closed(0.1, 5.0));
    k.core_min_px = c->number("core_min_px", k.core_min_px, Range::closed(0.5, 20.0));
    k.housing_radius_m = c->number("housing_radius", k.housing_radius_m, Range::closed(0.0, 0.03));
    k.housing_bgr = colour(*c, "housing_bgr", k.housing_bgr);
    k.glints_per_wheel = static_cast<int>(c->integer("glints_per_wheel", k.glints_per_wheel, 0, 32));
    k.glint_intensity = c->number("glint_intensity", k.glint_intensity, Range::closed(0.0, 5.0));
    k.glint_length_px = c->number("glint_length_px", k.glint_length_px, Range::closed(0.5, 200.0));
    k.glint_width_px = c->number("glint_width_px", k.glint_width_px, Range::closed(0.3, 50.0));
    k.glint_seed = static_cast<unsigned>(c->integer("glint_seed", k.glint_seed, 0, 1L << 31));
    k.motion_blur_px = c->number("motion_blur_px", k.motion_blur_px, Range::closed(0.0, 100.0));
    k.motion_blur_angle = c->number("motion_blur_angle_deg", 0.0, Range::closed(-360.0, 360.0)) * kDeg;
    k.vignetting = c->number("vignetting", k.vignetting, Range::closed(0.0, 1.0));
    k.shot_noise = c->number("shot_noise", k.shot_noise, Range::closed(0.0, 16.0));
    if (k.housing_radius_m > 0.0 && k.housing_radius_m <= s.leds.led_radius)
      c->fail("housing_radius", "must exceed leds.led_radius (or be 0: no housing)");
    c->finish();
  }
  if (auto c = r.optional_child("camera_latency")) {
    sim::FrameLatency& k = s.latency;
    k.min_s = c->number("min_s", k.min_s, Range::closed(0.0, 1.0));
    k.median_s = c->number("median_s", k.median_s, Range::closed(0.0, 1.0));
    k.p95_s = c->number("p95_s", k.p95_s, Range::closed(0.0, 2.0));
    if (k.median_s < k.min_s) c->fail("median_s", "must be >= min_s");
    if (k.p95_s < k.median_s) c->fail("p95_s", "must be >= median_s");
    if (k.p95_s > k.median_s && k.median_s == k.min_s)
      c->fail("median_s", "must be > min_s when p95_s is (a spread needs a median above the floor)");
    c->finish();
  }
  lines.note(r, "randomize");
  if (auto z = r.optional_child("randomize")) {
    sim::Randomization& k = s.randomize;
    k.panel_position = z->number("panel_position", 0.0, Range::closed(0.0, 0.3));
    k.panel_yaw = z->number("panel_yaw_deg", 0.0, Range::closed(0.0, 45.0)) * kDeg;
    k.valve_position = z->number("valve_position", 0.0, Range::closed(0.0, 0.2));
    k.valve_tilt = z->number("valve_tilt_deg", 0.0, Range::closed(0.0, 45.0)) * kDeg;
    k.spoke_angle = z->number("spoke_deg", 0.0, Range::closed(0.0, 180.0)) * kDeg;
    z->finish();
  }
  if (auto b = r.optional_child("robot")) {
    sim::RobotSim& k = s.robot;
    k.actuator_lag_s = b->number("actuator_lag_s", k.actuator_lag_s, Range::closed(0.0, 1.0));
    k.command_timeout_s = b->number("command_timeout_s", k.command_timeout_s, Range::open_closed(0.0, 10.0));
    k.encoder_noise = b->number("encoder_noise", k.encoder_noise, Range::closed(0.0, 0.05));
    k.internal_step_s = b->number("internal_step_s", k.internal_step_s, Range::open_closed(0.0, 0.01));
    k.finger_length = b->number("finger_length", k.finger_length, Range::open_closed(0.0, 0.3));
    k.palm_radius = b->number("palm_radius", k.palm_radius, Range::open_closed(0.0, 0.1));
    k.arm_radius = b->number("arm_radius", k.arm_radius, Range::closed(0.0, 0.2));
    k.start_q = robot.neutral;
    if (b->has("start_q")) k.start_q = b->numbers<7>("start_q", Range::closed(-3.2, 3.2));
    k.start_head_pan = b->number("start_head_pan_deg", 0.0, Range::closed(-90.0, 90.0)) * kDeg;
    if (auto e = b->optional_child("errors")) {
      sim::ModelErrors& m = k.errors;
      m.joint_offset = e->number("joint_offset_deg", 0.0, Range::closed(0.0, 5.0)) * kDeg;
      m.link_length = e->number("link_length", 0.0, Range::closed(0.0, 0.02));
      m.camera_position = e->number("camera_position", 0.0, Range::closed(0.0, 0.02));
      m.camera_rotation = e->number("camera_rotation_deg", 0.0, Range::closed(0.0, 5.0)) * kDeg;
      m.head_pan_offset = e->number("head_pan_offset_deg", 0.0, Range::closed(0.0, 5.0)) * kDeg;
      e->finish();
    }
    b->finish();
  } else {
    s.robot.start_q = robot.neutral;
  }
  s.angle_tolerance = r.number("turn_tolerance_deg", 10.0, Range::open_closed(0.0, 90.0)) * kDeg;

  if (r.has("schedule")) {
    for (ConfigReader c : r.child_list("schedule")) {
      lines.note_self(c);
      sim::OperatorCommand o;
      o.at_s = c.number("at_s", 0.0, Range::non_negative());
      const std::string name = c.string("valve");
      o.valve = sim::valve_index(s, name);
      if (o.valve < 0) c.fail("valve", "no valve named '" + name + "' (write it as panel/valve)");
      o.priority = static_cast<int>(c.integer("priority", 0, -1000, 1000));
      o.direction = read_direction(c, "direction");
      o.angle = c.number("angle_deg", 90.0, Range::open_closed(0.0, 1080.0)) * kDeg;
      o.timeout_s = c.number("timeout_s", o.timeout_s, Range::positive());
      c.finish();
      s.schedule.push_back(o);
    }
  }
  r.finish();

  const auto issues = sim::check_scene(s, robot);
  if (!issues.empty()) {
    const sim::SceneIssue& i = issues.front();
    std::string what = i.what;
    if (issues.size() > 1) what += " (and " + std::to_string(issues.size() - 1) + " more problem(s))";
    throw ConfigError(path, lines.find(i.key), i.key, what);
  }
  return s;
}

}  // namespace valved
