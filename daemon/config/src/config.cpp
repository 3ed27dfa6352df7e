#include "daemon/config/config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "daemon/config/config_error.hpp"
#include "daemon/config/config_reader.hpp"

namespace valved {

namespace {

namespace fs = std::filesystem;

std::string resolve(const std::string& file, const std::string& p) {
  if (p.empty() || fs::path(p).is_absolute()) return p;
  return (fs::path(file).parent_path() / p).lexically_normal().string();
}

// Two values that must be ordered: a < b (strict) or a <= b.
void require_order(ConfigReader& r, std::string_view key_a, double a, std::string_view key_b, double b,
                   bool strict) {
  if (strict ? !(a < b) : !(a <= b)) {
    std::ostringstream s;
    s << "must be " << (strict ? "below " : "at most ") << r.key_path(key_b) << " (" << b << "), got " << a;
    r.fail(key_a, s.str());
  }
}

ControlConfig read_control(ConfigReader r) {
  ControlConfig c;
  c.period_s = r.number("period_s", c.period_s, Range::open_closed(0.0, 1.0));
  c.kp = r.number("kp", c.kp, Range::positive());
  c.ko = r.number("ko", c.ko, Range::positive());
  c.kj = r.number("kj", c.kj, Range::non_negative());
  c.damping_min = r.number("damping_min", c.damping_min, Range::positive());
  c.damping_max = r.number("damping_max", c.damping_max, Range::positive());
  require_order(r, "damping_min", c.damping_min, "damping_max", c.damping_max, false);
  c.line_damping_max = r.number("line_damping_max", c.line_damping_max, Range::positive());
  require_order(r, "damping_min", c.damping_min, "line_damping_max", c.line_damping_max, false);
  c.line_kp = r.number("line_kp", c.line_kp, Range::open_closed(0.0, 10.0));
  c.plan_retreat_m = r.number("plan_retreat_m", c.plan_retreat_m, Range::closed(0.0, 0.5));
  c.arm_near_m = r.number("arm_near_m", c.arm_near_m, Range::closed(0.0, 1.0));
  c.arm_keep_out_m = r.number("arm_keep_out_m", c.arm_keep_out_m, Range::closed(0.0, 0.5));
  c.arm_guard_m = r.number("arm_guard_m", c.arm_guard_m, Range::closed(0.0, 0.5));
  c.swing_s0_rad = r.number("swing_s0_rad", c.swing_s0_rad, Range::positive());
  c.swing_s1_rad = r.number("swing_s1_rad", c.swing_s1_rad, Range::closed(-M_PI, M_PI));
  c.swing_e1_rad = r.number("swing_e1_rad", c.swing_e1_rad, Range::closed(-M_PI, M_PI));
  c.plan_joint_speed = r.number("plan_joint_speed", c.plan_joint_speed, Range::open_closed(0.0, 2.0));
  c.joint_speed_limit = r.number("joint_speed_limit", c.joint_speed_limit, Range::open_closed(0.0, 4.0));
  c.joint_limit_margin = r.number("joint_limit_margin", c.joint_limit_margin, Range::closed(0.0, 0.3));
  c.max_measurement_age_s = r.number("max_measurement_age_s", c.max_measurement_age_s, Range::positive());
  c.robot_state_timeout_s = r.number("robot_state_timeout_s", c.robot_state_timeout_s, Range::positive());
  c.overrun_fault_count = static_cast<int>(r.integer("overrun_fault_count", c.overrun_fault_count, 1, 1000));
  c.position_tolerance_m = r.number("position_tolerance_m", c.position_tolerance_m, Range::positive());
  c.orientation_tolerance_rad =
      r.number("orientation_tolerance_rad", c.orientation_tolerance_rad, Range::positive());
  c.min_speed_m_s = r.number("min_speed_m_s", c.min_speed_m_s, Range::closed(0.0, 0.05));
  c.min_angular_speed_rad_s =
      r.number("min_angular_speed_rad_s", c.min_angular_speed_rad_s, Range::closed(0.0, 0.3));
  c.joint_accel_limit = r.number("joint_accel_limit", c.joint_accel_limit, Range::positive());
  c.stall_timeout_s = r.number("stall_timeout_s", c.stall_timeout_s, Range::positive());
  c.vision_down_s = r.number("vision_down_s", c.vision_down_s, Range::positive());
  if (!(c.max_measurement_age_s >= c.period_s)) {
    r.fail("max_measurement_age_s",
           "must be at least one control period (" + std::to_string(c.period_s) + " s)");
  }
  r.finish();
  return c;
}

CameraConfig read_camera(ConfigReader r) {
  CameraConfig c;
  c.enabled = r.boolean("enabled", c.enabled);
  c.device = r.string("device", c.device);
  c.width = static_cast<int>(r.integer("width", c.width, 16, 8192));
  c.height = static_cast<int>(r.integer("height", c.height, 16, 8192));
  c.fps = r.number("fps", c.fps, Range::open_closed(0.0, 240.0));
  c.fx = r.number("fx", c.fx, Range::positive());
  c.fy = r.number("fy", c.fy, Range::positive());
  c.cx = r.number("cx", c.cx, Range::closed(0.0, c.width));
  c.cy = r.number("cy", c.cy, Range::closed(0.0, c.height));
  if (auto d = r.optional_child("distortion")) {
    c.distortion[0] = d->number("k1", 0.0, Range::closed(-10.0, 10.0));
    c.distortion[1] = d->number("k2", 0.0, Range::closed(-10.0, 10.0));
    c.distortion[2] = d->number("p1", 0.0, Range::closed(-1.0, 1.0));
    c.distortion[3] = d->number("p2", 0.0, Range::closed(-1.0, 1.0));
    c.distortion[4] = d->number("k3", 0.0, Range::closed(-10.0, 10.0));
    d->finish();
  }
  r.finish();
  return c;
}

CamerasConfig read_cameras(ConfigReader r) {
  CamerasConfig c;
  if (auto n = r.optional_child("head")) c.head = read_camera(*n);
  if (auto n = r.optional_child("left_hand")) c.left_hand = read_camera(*n);
  if (auto n = r.optional_child("right_hand")) c.right_hand = read_camera(*n);
  r.finish();
  return c;
}

CameraMountConfig read_camera_mount(ConfigReader r) {
  CameraMountConfig c;
  c.set = true;
  c.xyz = r.numbers<3>("xyz", Range::closed(-0.3, 0.3));
  c.rpy = r.numbers<3>("rpy", Range::closed(-6.3, 6.3));
  r.finish();
  return c;
}

HandCameraConfig read_hand_camera(ConfigReader r) {
  HandCameraConfig c;
  if (auto n = r.optional_child("left")) c.left = read_camera_mount(*n);
  if (auto n = r.optional_child("right")) c.right = read_camera_mount(*n);
  r.finish();
  return c;
}

VisionConfig read_vision(ConfigReader r) {
  VisionConfig c;
  c.detector = r.choice("detector", c.detector, {"fast", "paper"});
  c.pose = r.choice("pose", c.pose, {"ippe", "posit"});
  c.canny_low = r.number("canny_low", c.canny_low, Range::closed(0.0, 1000.0));
  c.canny_high = r.number("canny_high", c.canny_high, Range::closed(0.0, 1000.0));
  require_order(r, "canny_low", c.canny_low, "canny_high", c.canny_high, false);
  c.led_radius_min_px = r.number("led_radius_min_px", c.led_radius_min_px, Range::positive());
  c.led_radius_max_px = r.number("led_radius_max_px", c.led_radius_max_px, Range::positive());
  require_order(r, "led_radius_min_px", c.led_radius_min_px, "led_radius_max_px", c.led_radius_max_px, true);
  c.min_solidity = r.number("min_solidity", c.min_solidity, Range::closed(0.0, 1.0));
  c.led_square_side_m = r.number("led_square_side_m", c.led_square_side_m, Range::open_closed(0.0, 1.0));
  c.track_window_scale = r.number("track_window_scale", c.track_window_scale, Range::closed(1.0, 10.0));
  c.led_front_m = r.number("led_front_m", c.led_front_m, Range::closed(-0.1, 0.1));
  c.square_tolerance = r.number("square_tolerance", c.square_tolerance, Range::open_closed(0.0, 2.0));
  c.head_square_tolerance =
      r.number("head_square_tolerance", c.head_square_tolerance, Range::open_closed(0.0, 2.0));
  c.wheel_plane = r.choice("wheel_plane", c.wheel_plane, {"rim", "leds"});
  c.rim_radius_m = r.number("rim_radius_m", c.rim_radius_m, Range::open_closed(0.0, 1.0));
  c.rim_thickness_m = r.number("rim_thickness_m", c.rim_thickness_m, Range::open_closed(0.0, 0.2));
  c.rim_bgr = r.numbers<3>("rim_bgr", c.rim_bgr, Range::closed(0.0, 255.0));
  {
    const double mean = (c.rim_bgr[0] + c.rim_bgr[1] + c.rim_bgr[2]) / 3.0;
    double chroma = 0.0;
    for (double x : c.rim_bgr) chroma += (x - mean) * (x - mean);
    if (c.wheel_plane == "rim" && std::sqrt(chroma) < 10.0) {
      r.fail("rim_bgr", "is grey: the rim is found by its paint's colour (use wheel_plane: leds)");
    }
  }
  r.finish();
  return c;
}

ProcedureConfig read_procedure(ConfigReader r) {
  ProcedureConfig c;
  c.head_sweep_min_rad = r.number("head_sweep_min_rad", c.head_sweep_min_rad, Range::closed(-3.1416, 3.1416));
  c.head_sweep_max_rad = r.number("head_sweep_max_rad", c.head_sweep_max_rad, Range::closed(-3.1416, 3.1416));
  require_order(r, "head_sweep_min_rad", c.head_sweep_min_rad, "head_sweep_max_rad", c.head_sweep_max_rad,
                true);
  c.head_speed_rad_s = r.number("head_speed_rad_s", c.head_speed_rad_s, Range::open_closed(0.0, 3.0));
  c.roi_band = r.numbers<2>("roi_band", c.roi_band, Range::closed(0.0, 1.0));
  if (!(c.roi_band[0] < c.roi_band[1]))
    r.fail("roi_band", "the band's left edge must be below its right edge");
  c.looking_radius_m = r.number("looking_radius_m", c.looking_radius_m, Range::open_closed(0.0, 1.5));
  c.looking_height_m = r.number("looking_height_m", c.looking_height_m, Range::closed(-1.0, 1.5));
  c.looking_pitch_rad = r.number("looking_pitch_rad", c.looking_pitch_rad, Range::closed(-1.2, 1.5));
  c.zoom_distance_m = r.number("zoom_distance_m", c.zoom_distance_m, Range::open_closed(0.05, 2.0));
  c.zoom_frontal_weight = r.number("zoom_frontal_weight", c.zoom_frontal_weight, Range::closed(0.0, 1.0));
  c.zoom_via_m = r.number("zoom_via_m", c.zoom_via_m, Range::closed(0.0, 1.0));
  c.retreat_beyond_m = r.number("retreat_beyond_m", c.retreat_beyond_m, Range::closed(0.0, 2.0));
  c.filter_gate_rad =
      r.number("filter_gate_rad", c.filter_gate_rad, Range::open_closed(0.0, 1.5707963267948966));
  c.filter_sigmas = r.number("filter_sigmas", c.filter_sigmas, Range::positive());
  c.samples_per_estimate =
      static_cast<int>(r.integer("samples_per_estimate", c.samples_per_estimate, 1, 1000));
  c.t_wait_s = r.number("t_wait_s", c.t_wait_s, Range::non_negative());
  c.occlusion_timeout_s = r.number("occlusion_timeout_s", c.occlusion_timeout_s, Range::positive());
  c.approach_margin_m = r.number("approach_margin_m", c.approach_margin_m, Range::closed(0.0, 0.2));
  c.default_turn_deg = r.number("default_turn_deg", c.default_turn_deg, Range::open_closed(0.0, 360.0));
  c.default_direction = r.choice("default_direction", c.default_direction, {"cw", "ccw"});
  c.step_timeout_s = r.number("step_timeout_s", c.step_timeout_s, Range::positive());
  c.centring_tolerance_m =
      r.number("centring_tolerance_m", c.centring_tolerance_m, Range::open_closed(0.0, 0.1));
  c.zoom_limit_factor = r.number("zoom_limit_factor", c.zoom_limit_factor, Range::closed(1.0, 5.0));
  c.search_shift_s = r.number("search_shift_s", c.search_shift_s, Range::positive());
  c.search_shift_m = r.number("search_shift_m", c.search_shift_m, Range::closed(0.0, 0.3));
  c.reach_check_after_s = r.number("reach_check_after_s", c.reach_check_after_s, Range::non_negative());
  c.reach_good_margin = r.number("reach_good_margin", c.reach_good_margin, Range::closed(0.0, 1.0));
  c.return_backoff_m = r.number("return_backoff_m", c.return_backoff_m, Range::closed(0.0, 0.3));
  c.refine_samples = static_cast<int>(r.integer("refine_samples", c.refine_samples, 0, 100));
  c.approach_standoff_m =
      r.number("approach_standoff_m", c.approach_standoff_m, Range::open_closed(0.0, 1.0));
  c.insertion_depth_m = r.number("insertion_depth_m", c.insertion_depth_m, Range::closed(0.0, 0.2));
  c.approach_speed_m_s = r.number("approach_speed_m_s", c.approach_speed_m_s, Range::open_closed(0.0, 0.5));
  c.approach_servo_gain = r.number("approach_servo_gain", c.approach_servo_gain, Range::closed(0.0, 1.0));
  c.approach_servo_max_m = r.number("approach_servo_max_m", c.approach_servo_max_m, Range::closed(0.0, 0.05));
  c.turn_speed_rad_s = r.number("turn_speed_rad_s", c.turn_speed_rad_s, Range::open_closed(0.0, 4.0));
  c.turn_play_deg = r.number("turn_play_deg", c.turn_play_deg, Range::closed(0.0, 90.0));
  c.max_turn_extra_deg = r.number("max_turn_extra_deg", c.max_turn_extra_deg, Range::closed(0.0, 90.0));
  c.turn_verify_short_deg =
      r.number("turn_verify_short_deg", c.turn_verify_short_deg, Range::closed(0.0, 45.0));
  c.switched_off_s = r.number("switched_off_s", c.switched_off_s, Range::positive());
  c.max_search_attempts = static_cast<int>(r.integer("max_search_attempts", c.max_search_attempts, 1, 100));
  c.park_backoff_m = r.number("park_backoff_m", c.park_backoff_m, Range::closed(0.0, 0.5));
  c.park_left_rad = r.numbers<7>("park_left_rad", c.park_left_rad, Range::closed(-3.2, 3.2));
  c.park_right_rad = r.numbers<7>("park_right_rad", c.park_right_rad, Range::closed(-3.2, 3.2));
  c.spoke_count = static_cast<int>(r.integer("spoke_count", c.spoke_count, 2, 12));
  c.led_spoke_offset_rad =
      r.number("led_spoke_offset_rad", c.led_spoke_offset_rad, Range::closed(-3.1416, 3.1416));
  c.panels = static_cast<int>(r.integer("panels", c.panels, 1, 255));
  c.valves_per_panel = static_cast<int>(r.integer("valves_per_panel", c.valves_per_panel, 1, 255));
  c.max_turn_deg = r.number("max_turn_deg", c.max_turn_deg, Range::open_closed(0.0, 3600.0));
  if (c.insertion_depth_m < c.approach_margin_m) {
    r.fail("insertion_depth_m",
           "must be at least procedure.approach_margin_m (" + std::to_string(c.approach_margin_m) + ")");
  }
  if (c.default_turn_deg > c.max_turn_deg)
    r.fail("default_turn_deg", "must be at most procedure.max_turn_deg");
  r.finish();
  return c;
}

// The first bytes of a file (for a format check), empty when it cannot be read.
std::string file_head(const std::string& file, std::size_t n) {
  std::ifstream in(file, std::ios::binary);
  std::string head(n, '\0');
  in.read(head.data(), static_cast<std::streamsize>(n));
  head.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  return head;
}

DdsSecurityConfig read_dds_security(ConfigReader r) {
  DdsSecurityConfig c;
  c.enabled = r.boolean("enabled", c.enabled);
  // Enabled: every document is required. Disabled: they may be named ahead of deployment.
  auto path = [&](std::string_view key) {
    const std::string v = c.enabled ? r.string(key) : r.string(key, "");
    return resolve(r.file(), v);
  };
  c.identity_ca = path("identity_ca");
  c.identity_certificate = path("identity_certificate");
  c.private_key = path("private_key");
  c.permissions_ca = path("permissions_ca");
  c.governance = path("governance");
  c.permissions = path("permissions");
  c.plugin_dir = resolve(r.file(), r.string("plugin_dir", ""));
  r.finish();
  if (!c.enabled) return c;

  // A wrong file here would otherwise surface as an opaque handshake or plugin failure.
  auto require = [&](std::string_view key, const std::string& file, std::string_view marker,
                     const char* expected) {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) r.fail(key, "no such file: " + file);
    if (file_head(file, 4096).find(marker) == std::string::npos) {
      r.fail(key, file + " is not " + expected);
    }
  };
  require("identity_ca", c.identity_ca, "-----BEGIN", "a PEM certificate");
  require("identity_certificate", c.identity_certificate, "-----BEGIN", "a PEM certificate");
  require("private_key", c.private_key, "PRIVATE KEY-----", "a PEM private key");
  require("permissions_ca", c.permissions_ca, "-----BEGIN", "a PEM certificate");
  require("governance", c.governance, "pkcs7-signature",
          "a signed S/MIME document (openssl smime -sign -text ...)");
  require("permissions", c.permissions, "pkcs7-signature",
          "a signed S/MIME document (openssl smime -sign -text ...)");
  std::error_code ec;
  if (!c.plugin_dir.empty() && !fs::is_directory(c.plugin_dir, ec)) {
    r.fail("plugin_dir", "no such directory: " + c.plugin_dir);
  }
  return c;
}

}  // namespace

Config load_config(const std::string& path) {
  const YamlNode root = parse_yaml_file(path);
  ConfigReader r(root, path, "");
  Config c;
  c.file = path;
  if (auto n = r.optional_child("control")) c.control = read_control(*n);
  if (auto n = r.optional_child("cameras")) c.cameras = read_cameras(*n);
  if (auto n = r.optional_child("hand_camera")) c.hand_camera = read_hand_camera(*n);
  if (auto n = r.optional_child("vision")) c.vision = read_vision(*n);
  if (auto n = r.optional_child("procedure")) c.procedure = read_procedure(*n);
  if (auto n = r.optional_child("robot")) {
    c.robot.model = n->string("model", c.robot.model);
    n->finish();
  }
  if (auto n = r.optional_child("backend")) {
    c.backend.kind = n->choice("kind", c.backend.kind, {"sim", "dds"});
    c.backend.scene = n->string("scene", c.backend.scene);
    c.backend.seed = n->integer("seed", c.backend.seed, 0, 2147483647L);
    c.backend.time_scale = n->number("time_scale", c.backend.time_scale, Range::open_closed(0.0, 1000.0));
    n->finish();
  }
  if (auto n = r.optional_child("dds")) {
    c.dds.domain_id = static_cast<int>(n->integer("domain_id", c.dds.domain_id, 0, 232));
    c.dds.config = n->string("config", c.dds.config);
    c.dds.robot_id = n->string("robot_id", c.dds.robot_id);
    c.dds.status_rate_hz = n->number("status_rate_hz", c.dds.status_rate_hz, Range::open_closed(0.0, 1000.0));
    if (auto sec = n->optional_child("security")) c.dds.security = read_dds_security(*sec);
    n->finish();
  }
  if (auto n = r.optional_child("rt")) {
    c.rt.policy = n->choice("policy", c.rt.policy, {"enforce", "try"});
    c.rt.priority = static_cast<int>(n->integer("priority", c.rt.priority, 1, 99));
    c.rt.cpu = static_cast<int>(n->integer("cpu", c.rt.cpu, -1, 1023));
    c.rt.lock_memory = n->boolean("lock_memory", c.rt.lock_memory);
    c.rt.isolate = n->boolean("isolate", c.rt.isolate);
    c.rt.idle_poll = n->boolean("idle_poll", c.rt.idle_poll);
    n->finish();
  }
  r.finish();

  c.robot.model = resolve(path, c.robot.model);
  c.backend.scene = resolve(path, c.backend.scene);
  c.dds.config = resolve(path, c.dds.config);
  // Files a config names must exist, so a typo fails here and not at start-up of a thread.
  auto require_file = [&](const std::string& section, const std::string& key, const std::string& file) {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
      const YamlNode* s = nullptr;
      for (const auto& [k, v] : root.map) {
        if (k == section) s = &v;
      }
      int line = 0;
      if (s != nullptr) {
        line = s->key_line;
        for (const auto& [k, v] : s->map) {
          if (k == key) line = v.key_line;
        }
      }
      throw ConfigError(path, line, section + "." + key, "no such file: " + file);
    }
  };
  require_file("robot", "model", c.robot.model);
  if (c.backend.kind == "sim") require_file("backend", "scene", c.backend.scene);
  require_file("dds", "config", c.dds.config);
  return c;
}

std::string to_yaml(const Config& c) {
  std::ostringstream o;
  o.precision(10);
  auto list = [](const std::array<double, 7>& v) {
    std::ostringstream l;
    l.precision(10);
    l << "[";
    for (std::size_t i = 0; i < v.size(); ++i) l << (i ? ", " : "") << v[i];
    return l.str() + "]";
  };
  auto cam = [&](const char* name, const CameraConfig& k) {
    o << "  " << name << ":\n"
      << "    enabled: " << (k.enabled ? "true" : "false") << "\n"
      << "    device: " << k.device << "\n"
      << "    width: " << k.width << "\n    height: " << k.height << "\n    fps: " << k.fps << "\n"
      << "    fx: " << k.fx << "\n    fy: " << k.fy << "\n    cx: " << k.cx << "\n    cy: " << k.cy << "\n"
      << "    distortion: {k1: " << k.distortion[0] << ", k2: " << k.distortion[1]
      << ", p1: " << k.distortion[2] << ", p2: " << k.distortion[3] << ", k3: " << k.distortion[4] << "}\n";
  };
  const auto& ct = c.control;
  o << "# effective configuration of " << c.file << "\n"
    << "control:\n  period_s: " << ct.period_s << "\n  kp: " << ct.kp << "\n  ko: " << ct.ko
    << "\n  kj: " << ct.kj << "\n  damping_min: " << ct.damping_min << "\n  damping_max: " << ct.damping_max
    << "\n  line_damping_max: " << ct.line_damping_max << "\n  line_kp: " << ct.line_kp
    << "\n  plan_retreat_m: " << ct.plan_retreat_m << "\n  arm_near_m: " << ct.arm_near_m
    << "\n  arm_keep_out_m: " << ct.arm_keep_out_m << "\n  arm_guard_m: " << ct.arm_guard_m
    << "\n  swing_s0_rad: " << ct.swing_s0_rad << "\n  swing_s1_rad: " << ct.swing_s1_rad
    << "\n  swing_e1_rad: " << ct.swing_e1_rad << "\n  plan_joint_speed: " << ct.plan_joint_speed
    << "\n  joint_speed_limit: " << ct.joint_speed_limit
    << "\n  joint_limit_margin: " << ct.joint_limit_margin
    << "\n  max_measurement_age_s: " << ct.max_measurement_age_s
    << "\n  robot_state_timeout_s: " << ct.robot_state_timeout_s
    << "\n  overrun_fault_count: " << ct.overrun_fault_count
    << "\n  position_tolerance_m: " << ct.position_tolerance_m
    << "\n  orientation_tolerance_rad: " << ct.orientation_tolerance_rad
    << "\n  min_speed_m_s: " << ct.min_speed_m_s
    << "\n  min_angular_speed_rad_s: " << ct.min_angular_speed_rad_s
    << "\n  joint_accel_limit: " << ct.joint_accel_limit << "\n  stall_timeout_s: " << ct.stall_timeout_s
    << "\n  vision_down_s: " << ct.vision_down_s << "\n";
  o << "cameras:\n";
  cam("head", c.cameras.head);
  cam("left_hand", c.cameras.left_hand);
  cam("right_hand", c.cameras.right_hand);
  auto mount = [&o](const char* side, const CameraMountConfig& m) {
    if (!m.set) return;
    o << "  " << side << ":\n    xyz: [" << m.xyz[0] << ", " << m.xyz[1] << ", " << m.xyz[2]
      << "]\n    rpy: [" << m.rpy[0] << ", " << m.rpy[1] << ", " << m.rpy[2] << "]\n";
  };
  if (c.hand_camera.left.set || c.hand_camera.right.set) {
    o << "hand_camera:\n";
    mount("left", c.hand_camera.left);
    mount("right", c.hand_camera.right);
  } else {
    o << "hand_camera: {}  # the robot model's hand_to_camera\n";
  }
  const auto& v = c.vision;
  o << "vision:\n  detector: " << v.detector << "\n  pose: " << v.pose << "\n  canny_low: " << v.canny_low
    << "\n  canny_high: " << v.canny_high << "\n  led_radius_min_px: " << v.led_radius_min_px
    << "\n  led_radius_max_px: " << v.led_radius_max_px << "\n  min_solidity: " << v.min_solidity
    << "\n  led_square_side_m: " << v.led_square_side_m << "\n  track_window_scale: " << v.track_window_scale
    << "\n  led_front_m: " << v.led_front_m << "\n  square_tolerance: " << v.square_tolerance
    << "\n  head_square_tolerance: " << v.head_square_tolerance << "\n  wheel_plane: " << v.wheel_plane
    << "\n  rim_radius_m: " << v.rim_radius_m << "\n  rim_thickness_m: " << v.rim_thickness_m
    << "\n  rim_bgr: [" << v.rim_bgr[0] << ", " << v.rim_bgr[1] << ", " << v.rim_bgr[2] << "]\n";
  const auto& p = c.procedure;
  o << "procedure:\n  head_sweep_min_rad: " << p.head_sweep_min_rad
    << "\n  head_sweep_max_rad: " << p.head_sweep_max_rad << "\n  head_speed_rad_s: " << p.head_speed_rad_s
    << "\n  roi_band: [" << p.roi_band[0] << ", " << p.roi_band[1]
    << "]\n  looking_radius_m: " << p.looking_radius_m << "\n  looking_height_m: " << p.looking_height_m
    << "\n  looking_pitch_rad: " << p.looking_pitch_rad << "\n  zoom_distance_m: " << p.zoom_distance_m
    << "\n  zoom_frontal_weight: " << p.zoom_frontal_weight << "\n  zoom_via_m: " << p.zoom_via_m
    << "\n  retreat_beyond_m: " << p.retreat_beyond_m << "\n  filter_gate_rad: " << p.filter_gate_rad
    << "\n  filter_sigmas: " << p.filter_sigmas << "\n  samples_per_estimate: " << p.samples_per_estimate
    << "\n  t_wait_s: " << p.t_wait_s << "\n  occlusion_timeout_s: " << p.occlusion_timeout_s
    << "\n  approach_margin_m: " << p.approach_margin_m << "\n  default_turn_deg: " << p.default_turn_deg
    << "\n  default_direction: " << p.default_direction << "\n  step_timeout_s: " << p.step_timeout_s
    << "\n  centring_tolerance_m: " << p.centring_tolerance_m
    << "\n  zoom_limit_factor: " << p.zoom_limit_factor << "\n  search_shift_s: " << p.search_shift_s
    << "\n  search_shift_m: " << p.search_shift_m << "\n  reach_check_after_s: " << p.reach_check_after_s
    << "\n  reach_good_margin: " << p.reach_good_margin << "\n  return_backoff_m: " << p.return_backoff_m
    << "\n  refine_samples: " << p.refine_samples << "\n  approach_standoff_m: " << p.approach_standoff_m
    << "\n  insertion_depth_m: " << p.insertion_depth_m << "\n  approach_speed_m_s: " << p.approach_speed_m_s
    << "\n  approach_servo_gain: " << p.approach_servo_gain
    << "\n  approach_servo_max_m: " << p.approach_servo_max_m
    << "\n  turn_speed_rad_s: " << p.turn_speed_rad_s << "\n  turn_play_deg: " << p.turn_play_deg
    << "\n  max_turn_extra_deg: " << p.max_turn_extra_deg
    << "\n  turn_verify_short_deg: " << p.turn_verify_short_deg << "\n  switched_off_s: " << p.switched_off_s
    << "\n  max_search_attempts: " << p.max_search_attempts << "\n  park_backoff_m: " << p.park_backoff_m
    << "\n  park_left_rad: " << list(p.park_left_rad) << "\n  park_right_rad: " << list(p.park_right_rad)
    << "\n  spoke_count: " << p.spoke_count << "\n  led_spoke_offset_rad: " << p.led_spoke_offset_rad
    << "\n  panels: " << p.panels << "\n  valves_per_panel: " << p.valves_per_panel
    << "\n  max_turn_deg: " << p.max_turn_deg << "\n";
  o << "robot:\n  model: " << c.robot.model << "\n";
  o << "backend:\n  kind: " << c.backend.kind << "\n  scene: " << c.backend.scene
    << "\n  seed: " << c.backend.seed << "\n  time_scale: " << c.backend.time_scale << "\n";
  o << "dds:\n  domain_id: " << c.dds.domain_id << "\n  config: " << c.dds.config
    << "\n  robot_id: " << c.dds.robot_id << "\n  status_rate_hz: " << c.dds.status_rate_hz << "\n";
  const auto& sec = c.dds.security;
  o << "  security:\n    enabled: " << (sec.enabled ? "true" : "false") << "\n";
  // Empty paths are left out: an empty value is not valid YAML input for these keys.
  for (const auto& [key, value] : {std::pair<const char*, const std::string&>{"identity_ca", sec.identity_ca},
                                   {"identity_certificate", sec.identity_certificate},
                                   {"private_key", sec.private_key},
                                   {"permissions_ca", sec.permissions_ca},
                                   {"governance", sec.governance},
                                   {"permissions", sec.permissions},
                                   {"plugin_dir", sec.plugin_dir}}) {
    if (!value.empty()) o << "    " << key << ": " << value << "\n";
  }
  o << "rt:\n  policy: " << c.rt.policy << "\n  priority: " << c.rt.priority << "\n  cpu: " << c.rt.cpu
    << "\n  lock_memory: " << (c.rt.lock_memory ? "true" : "false")
    << "\n  isolate: " << (c.rt.isolate ? "true" : "false")
    << "\n  idle_poll: " << (c.rt.idle_poll ? "true" : "false") << "\n";
  return o.str();
}

}  // namespace valved
