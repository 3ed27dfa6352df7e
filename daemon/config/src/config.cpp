#include "daemon/config/config.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string_view>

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
void require_order(const ConfigReader& r, std::string_view key_a, double a, std::string_view key_b, double b,
                   bool strict) {
  if (strict ? !(a < b) : !(a <= b)) {
    std::ostringstream s;
    s << "must be " << (strict ? "below " : "at most ") << r.key_path(key_b) << " (" << b << "), got " << a;
    r.fail(key_a, s.str());
  }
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

// ---------------------------------------------------------------------------------------------
// The key table: every key of the file, in file order, with the field it sets and its check. It is
// walked by Reader (load_config: YAML into the fields, a key left out keeps its initialiser) and by
// Flatten (to_yaml, config_values: the fields back out), so a key is named in one place only. The
// checks that relate keys run after a section's keys, on the section's reader.

template <class V>
void control_keys(V& v, ControlConfig& c, fsm::CoreParams& k) {
  v.number("period_s", c.period_s, Range::open_closed(0.0, 1.0));
  v.number("kp", c.kp, Range::positive());
  v.number("ko", c.ko, Range::positive());
  v.number("kj", c.kj, Range::non_negative());
  v.number("damping_min", c.damping_min, Range::positive());
  v.number("damping_max", c.damping_max, Range::positive());
  v.number("line_damping_max", k.line_damping_max, Range::positive());
  v.number("line_kp", k.line_kp, Range::open_closed(0.0, 10.0));
  v.number("plan_retreat_m", k.plan_retreat_m, Range::closed(0.0, 0.5));
  v.number("arm_near_m", k.arm_near_m, Range::closed(0.0, 1.0));
  v.number("arm_keep_out_m", k.arm_keep_out_m, Range::closed(0.0, 0.5));
  v.number("wheel_keep_out_m", k.wheel_keep_out_m, Range::closed(0.0, 0.5));
  v.number("arm_guard_m", k.arm_guard_m, Range::closed(0.0, 0.5));
  v.number("swing_s0_rad", k.swing.s0_rad, Range::positive());
  v.number("swing_s1_rad", k.swing.s1_rad, Range::closed(-M_PI, M_PI));
  v.number("swing_e1_rad", k.swing.e1_rad, Range::closed(-M_PI, M_PI));
  v.number("plan_joint_speed", k.plan_joint_speed, Range::open_closed(0.0, 2.0));
  v.number("joint_speed_limit", c.joint_speed_limit, Range::open_closed(0.0, 4.0));
  v.number("joint_limit_margin", c.joint_limit_margin, Range::closed(0.0, 0.3));
  v.number("max_measurement_age_s", k.max_measurement_age_s, Range::positive());
  v.number("robot_state_timeout_s", k.robot_state_timeout_s, Range::positive());
  v.integer("overrun_fault_count", c.overrun_fault_count, 1, 1000);
  v.number("position_tolerance_m", c.position_tolerance_m, Range::positive());
  v.number("orientation_tolerance_rad", c.orientation_tolerance_rad, Range::positive());
  v.number("min_speed_m_s", c.min_speed_m_s, Range::closed(0.0, 0.05));
  v.number("min_angular_speed_rad_s", c.min_angular_speed_rad_s, Range::closed(0.0, 0.3));
  v.number("joint_accel_limit", k.joint_accel_limit, Range::positive());
  v.number("stall_timeout_s", k.stall_timeout_s, Range::positive());
  v.number("vision_down_s", k.vision_down_s, Range::positive());
}

void check_control(const ConfigReader& r, const ControlConfig& c, const fsm::CoreParams& k) {
  require_order(r, "damping_min", c.damping_min, "damping_max", c.damping_max, false);
  require_order(r, "damping_min", c.damping_min, "line_damping_max", k.line_damping_max, false);
  if (!(k.max_measurement_age_s >= c.period_s)) {
    r.fail("max_measurement_age_s",
           "must be at least one control period (" + std::to_string(c.period_s) + " s)");
  }
}

// A DDS topic name as Cyclone and ROS 2 take it: "rt/cameras/head_camera/image" (ROS 2 maps its
// /a/b to rt/a/b, so a leading '/' is a ROS name given where the DDS one belongs).
void check_topic(const ConfigReader& r, std::string_view key, const std::string& topic) {
  if (!topic.empty() && topic.front() == '/') {
    r.fail(key, "a DDS topic name, not a ROS one: '" + topic + "' is 'rt" + topic + "' on DDS");
  }
  const bool chars_ok = std::all_of(topic.begin(), topic.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '/';
  });
  if (topic.empty() || !chars_ok || topic.front() == '/' || topic.back() == '/' ||
      topic.find("//") != std::string::npos) {
    r.fail(key, "not a DDS topic name (letters, digits, '_' and inner '/'), got '" + topic + "'");
  }
}

template <class V>
void camera_keys(V& v, CameraConfig& c) {
  v.boolean("enabled", c.enabled);
  v.text("device", c.device);
  v.text("topic", c.topic);
  v.integer("width", c.width, 16, 8192);
  v.integer("height", c.height, 16, 8192);
  v.number("fps", c.fps, Range::open_closed(0.0, 240.0));
  v.number("fx", c.fx, Range::positive());
  v.number("fy", c.fy, Range::positive());
  v.number("cx", c.cx, Range::closed(0.0, c.width));
  v.number("cy", c.cy, Range::closed(0.0, c.height));
  v.section("distortion", [&](V& d) {
    d.number("k1", c.distortion[0], Range::closed(-10.0, 10.0));
    d.number("k2", c.distortion[1], Range::closed(-10.0, 10.0));
    d.number("p1", c.distortion[2], Range::closed(-1.0, 1.0));
    d.number("p2", c.distortion[3], Range::closed(-1.0, 1.0));
    d.number("k3", c.distortion[4], Range::closed(-10.0, 10.0));
  });
}

template <class V>
void vision_keys(V& v, VisionConfig& c) {
  v.choice("detector", c.detector, {"fast", "paper"});
  v.choice("pose", c.pose, {"ippe", "posit"});
  v.number("canny_low", c.canny_low, Range::closed(0.0, 1000.0));
  v.number("canny_high", c.canny_high, Range::closed(0.0, 1000.0));
  v.number("led_radius_min_px", c.led_radius_min_px, Range::positive());
  v.number("led_radius_max_px", c.led_radius_max_px, Range::positive());
  v.number("min_solidity", c.min_solidity, Range::closed(0.0, 1.0));
  v.number("led_square_side_m", c.led_square_side_m, Range::open_closed(0.0, 1.0));
  v.number("track_window_scale", c.track_window_scale, Range::closed(1.0, 10.0));
  v.number("led_front_m", c.led_front_m, Range::closed(-0.1, 0.1));
  v.number("square_tolerance", c.square_tolerance, Range::open_closed(0.0, 2.0));
  v.number("head_square_tolerance", c.head_square_tolerance, Range::open_closed(0.0, 2.0));
  v.choice("wheel_plane", c.wheel_plane, {"rim", "leds"});
  v.number("rim_radius_m", c.rim_radius_m, Range::open_closed(0.0, 1.0));
  v.number("rim_thickness_m", c.rim_thickness_m, Range::open_closed(0.0, 0.2));
  v.numbers("rim_bgr", c.rim_bgr, Range::closed(0.0, 255.0));
}

void check_vision(const ConfigReader& r, const VisionConfig& c) {
  require_order(r, "canny_low", c.canny_low, "canny_high", c.canny_high, false);
  require_order(r, "led_radius_min_px", c.led_radius_min_px, "led_radius_max_px", c.led_radius_max_px, true);
  const double mean = (c.rim_bgr[0] + c.rim_bgr[1] + c.rim_bgr[2]) / 3.0;
  double chroma = 0.0;
  for (double x : c.rim_bgr) chroma += (x - mean) * (x - mean);
  if (c.wheel_plane == "rim" && std::sqrt(chroma) < 10.0) {
    r.fail("rim_bgr", "is grey: the rim is found by its paint's colour (use wheel_plane: leds)");
  }
}

template <class V>
void procedure_keys(V& v, ProcedureConfig& c) {
  v.number("head_sweep_min_rad", c.head_sweep_min_rad, Range::closed(-3.1416, 3.1416));
  v.number("head_sweep_max_rad", c.head_sweep_max_rad, Range::closed(-3.1416, 3.1416));
  v.integer("not_found_sweeps", c.not_found_sweeps, 1, 100);
  v.number("head_speed_rad_s", c.head_speed_rad_s, Range::open_closed(0.0, 3.0));
  v.numbers("roi_band", c.roi_band, Range::closed(0.0, 1.0));
  v.number("looking_radius_m", c.looking_radius_m, Range::open_closed(0.0, 1.5));
  v.number("looking_height_m", c.looking_height_m, Range::closed(-1.0, 1.5));
  v.number("looking_pitch_rad", c.looking_pitch_rad, Range::closed(-1.2, 1.5));
  v.number("looking_distance_m", c.looking_distance_m, Range::closed(0.0, 1.5));
  v.number("looking_height_range_m", c.looking_height_range_m, Range::closed(0.0, 1.0));
  v.number("looking_off_axis_rad", c.looking_off_axis_rad, Range::closed(0.0, 1.5));
  v.number("zoom_distance_m", c.zoom_distance_m, Range::open_closed(0.05, 2.0));
  v.number("zoom_frontal_weight", c.zoom_frontal_weight, Range::closed(0.0, 1.0));
  v.number("retreat_beyond_m", c.retreat_beyond_m, Range::closed(0.0, 2.0));
  v.number("zoom_via_m", c.zoom_via_m, Range::closed(0.0, 1.0));
  v.number("filter_gate_rad", c.filter_gate_rad, Range::open_closed(0.0, 1.5707963267948966));
  v.number("filter_sigmas", c.filter_sigmas, Range::positive());
  v.integer("samples_per_estimate", c.samples_per_estimate, 1, 1000);
  v.number("t_wait_s", c.t_wait_s, Range::non_negative());
  v.number("occlusion_timeout_s", c.occlusion_timeout_s, Range::positive());
  v.number("approach_margin_m", c.approach_margin_m, Range::closed(0.0, 0.2));
  v.number("default_turn_deg", c.default_turn_deg, Range::open_closed(0.0, 360.0));
  v.choice("default_direction", c.default_direction, {"cw", "ccw"});
  v.number("step_timeout_s", c.step_timeout_s, Range::positive());
  v.number("centring_tolerance_m", c.centring_tolerance_m, Range::open_closed(0.0, 0.1));
  v.number("zoom_limit_factor", c.zoom_limit_factor, Range::closed(1.0, 5.0));
  v.number("search_shift_s", c.search_shift_s, Range::positive());
  v.number("search_shift_m", c.search_shift_m, Range::closed(0.0, 0.3));
  v.number("reach_check_after_s", c.reach_check_after_s, Range::non_negative());
  v.number("reach_good_margin", c.reach_good_margin, Range::closed(0.0, 1.0));
  v.number("return_backoff_m", c.return_backoff_m, Range::closed(0.0, 0.3));
  v.integer("refine_samples", c.refine_samples, 0, 100);
  v.number("approach_standoff_m", c.approach_standoff_m, Range::open_closed(0.0, 1.0));
  v.number("insertion_depth_m", c.insertion_depth_m, Range::closed(0.0, 0.2));
  v.number("approach_speed_m_s", c.approach_speed_m_s, Range::open_closed(0.0, 0.5));
  v.number("approach_servo_gain", c.approach_servo_gain, Range::closed(0.0, 1.0));
  v.number("approach_servo_max_m", c.approach_servo_max_m, Range::closed(0.0, 0.05));
  v.number("turn_speed_rad_s", c.turn_speed_rad_s, Range::open_closed(0.0, 4.0));
  v.degrees("turn_play_deg", c.turn_play_rad, Range::closed(0.0, 90.0));
  v.degrees("max_turn_extra_deg", c.max_turn_extra_rad, Range::closed(0.0, 90.0));
  v.degrees("turn_verify_short_deg", c.turn_verify_short_rad, Range::closed(0.0, 45.0));
  v.number("switched_off_s", c.switched_off_s, Range::positive());
  v.integer("max_search_attempts", c.max_search_attempts, 1, 100);
  v.number("park_backoff_m", c.park_backoff_m, Range::closed(0.0, 0.5));
  v.joints("park_left_rad", c.park_q[0], Range::closed(-3.2, 3.2));
  v.joints("park_right_rad", c.park_q[1], Range::closed(-3.2, 3.2));
  v.integer("spoke_count", c.spoke_count, 2, 12);
  v.number("led_spoke_offset_rad", c.led_spoke_offset_rad, Range::closed(-3.1416, 3.1416));
  v.integer("panels", c.panels, 1, 255);
  v.integer("valves_per_panel", c.valves_per_panel, 1, 255);
  v.number("max_turn_deg", c.max_turn_deg, Range::open_closed(0.0, 3600.0));
}

void check_procedure(const ConfigReader& r, const ProcedureConfig& c) {
  require_order(r, "head_sweep_min_rad", c.head_sweep_min_rad, "head_sweep_max_rad", c.head_sweep_max_rad,
                true);
  if (!(c.roi_band[0] < c.roi_band[1]))
    r.fail("roi_band", "the band's left edge must be below its right edge");
  if (c.insertion_depth_m < c.approach_margin_m) {
    r.fail("insertion_depth_m",
           "must be at least procedure.approach_margin_m (" + std::to_string(c.approach_margin_m) + ")");
  }
  if (c.default_turn_deg > c.max_turn_deg)
    r.fail("default_turn_deg", "must be at most procedure.max_turn_deg");
}

template <class V>
void robot_topic_keys(V& v, RobotTopicsConfig& t) {
  v.text("joint_states", t.joint_states);
  v.text("left_command", t.left_command);
  v.text("right_command", t.right_command);
  v.text("head_command", t.head_command);
  v.text("head_state", t.head_state);
  v.text("robot_state", t.robot_state);
}

void check_robot_topics(const ConfigReader& r, const RobotTopicsConfig& t) {
  for (const auto& [key, name] : {std::pair<const char*, const std::string&>{"joint_states", t.joint_states},
                                  {"left_command", t.left_command},
                                  {"right_command", t.right_command},
                                  {"head_command", t.head_command},
                                  {"head_state", t.head_state},
                                  {"robot_state", t.robot_state}}) {
    check_topic(r, key, name);
  }
}

template <class V>
void config_keys(V& v, Config& c) {
  v.section(
      "control", [&](V& s) { control_keys(s, c.control, c.core); },
      [&](const ConfigReader& r) { check_control(r, c.control, c.core); });
  v.section(
      "cameras",
      [&](V& s) {
        for (const auto& entry : {std::pair<const char*, CameraConfig&>{"head", c.cameras.head},
                                  {"left_hand", c.cameras.left_hand},
                                  {"right_hand", c.cameras.right_hand}}) {
          // Not a structured binding: clang 14 cannot capture one in a lambda (C++20 P1091).
          const char* key = entry.first;
          CameraConfig& cam = entry.second;
          s.section(
              key, [&](V& k) { camera_keys(k, cam); },
              [&](const ConfigReader& r) { check_topic(r, "topic", cam.topic); });
        }
        s.text("request_topic", c.cameras.request_topic);
      },
      [&](const ConfigReader& r) { check_topic(r, "request_topic", c.cameras.request_topic); });
  v.hand_camera("hand_camera", c.hand_camera);
  v.section(
      "vision", [&](V& s) { vision_keys(s, c.vision); },
      [&](const ConfigReader& r) { check_vision(r, c.vision); });
  v.section(
      "procedure", [&](V& s) { procedure_keys(s, c.procedure); },
      [&](const ConfigReader& r) { check_procedure(r, c.procedure); });
  v.section("robot", [&](V& s) { s.text("model", c.robot.model); });
  v.section("backend", [&](V& s) {
    s.choice("kind", c.backend.kind, {"sim", "dds"});
    s.text("scene", c.backend.scene);
    s.integer("seed", c.backend.seed, 0, 2147483647L);
    s.number("time_scale", c.backend.time_scale, Range::open_closed(0.0, 1000.0));
    s.section(
        "topics", [&](V& t) { robot_topic_keys(t, c.backend.topics); },
        [&](const ConfigReader& r) { check_robot_topics(r, c.backend.topics); });
  });
  v.section("dds", [&](V& s) {
    s.integer("domain_id", c.dds.domain_id, 0, 232);
    s.text("config", c.dds.config);
    s.text("robot_id", c.dds.robot_id);
    s.number("status_rate_hz", c.dds.status_rate_hz, Range::open_closed(0.0, 1000.0));
    s.security("security", c.dds.security);
  });
  v.section("rt", [&](V& s) {
    s.choice("policy", c.rt.policy, {"enforce", "try"});
    s.integer("priority", c.rt.priority, 1, 99);
    s.integer("cpu", c.rt.cpu, -1, 1023);
    s.boolean("lock_memory", c.rt.lock_memory);
    s.boolean("isolate", c.rt.isolate);
    s.boolean("idle_poll", c.rt.idle_poll);
  });
}

struct NoCheck {
  void operator()(const ConfigReader&) const noexcept {}
};

// The table's YAML -> fields walk.
class Reader {
 public:
  explicit Reader(ConfigReader& r) : r_(r) {}

  void number(std::string_view key, double& f, Range range) { f = r_.number(key, f, range); }
  /// The file in degrees, the field in radians.
  void degrees(std::string_view key, double& rad, Range range) {
    if (r_.raw(key) != nullptr) rad = r_.number(key, range) * M_PI / 180.0;
  }
  template <class I>
  void integer(std::string_view key, I& f, long lo, long hi) {
    f = static_cast<I>(r_.integer(key, static_cast<long>(f), lo, hi));
  }
  void boolean(std::string_view key, bool& f) { f = r_.boolean(key, f); }
  void text(std::string_view key, std::string& f) { f = r_.string(key, f); }
  void choice(std::string_view key, std::string& f, std::initializer_list<const char*> options) {
    f = r_.choice(key, f, options);
  }
  template <std::size_t N>
  void numbers(std::string_view key, std::array<double, N>& f, Range range) {
    f = r_.numbers<N>(key, f, range);
  }
  void joints(std::string_view key, kinematics::JointVector& q, Range range) {
    if (r_.raw(key) == nullptr) return;
    const std::array<double, 7> v = r_.numbers<7>(key, range);
    for (std::size_t i = 0; i < v.size(); ++i) q[static_cast<Eigen::Index>(i)] = v[i];
  }
  template <class Keys, class Check = NoCheck>
  void section(std::string_view key, Keys&& keys, Check&& check = {}) {
    if (auto n = r_.optional_child(key)) {
      Reader s(*n);
      keys(s);
      check(*n);
      n->finish();
    }
  }
  void hand_camera(std::string_view key, HandCameraConfig& c) {
    auto mount = [](ConfigReader r, CameraMountConfig& m) {
      m.set = true;
      m.xyz = r.numbers<3>("xyz", Range::closed(-0.3, 0.3));
      m.rpy = r.numbers<3>("rpy", Range::closed(-6.3, 6.3));
      r.finish();
    };
    if (auto n = r_.optional_child(key)) {
      if (auto l = n->optional_child("left")) mount(*l, c.left);
      if (auto r = n->optional_child("right")) mount(*r, c.right);
      n->finish();
    }
  }
  void security(std::string_view key, DdsSecurityConfig& c) {
    if (auto n = r_.optional_child(key)) c = read_dds_security(*n);
  }

 private:
  ConfigReader& r_;
};

// The table's fields -> (dotted key, text) walk.
class Flatten {
 public:
  explicit Flatten(int precision) : precision_(precision) {}

  void number(std::string_view key, const double& f, Range) { put(key, fmt(f)); }
  void degrees(std::string_view key, const double& rad, Range) { put(key, fmt(rad * 180.0 / M_PI)); }
  template <class I>
  void integer(std::string_view key, const I& f, long, long) {
    put(key, std::to_string(f));
  }
  void boolean(std::string_view key, const bool& f) { put(key, f ? "true" : "false"); }
  void text(std::string_view key, const std::string& f) { put(key, f); }
  void choice(std::string_view key, const std::string& f, std::initializer_list<const char*>) { put(key, f); }
  template <std::size_t N>
  void numbers(std::string_view key, const std::array<double, N>& f, Range) {
    put(key, list(f.data(), N));
  }
  void joints(std::string_view key, const kinematics::JointVector& q, Range) {
    put(key, list(q.data(), static_cast<std::size_t>(q.size())));
  }
  template <class Keys, class Check = NoCheck>
  void section(std::string_view key, Keys&& keys, Check&& = {}) {
    const std::string outer = prefix_;
    prefix_ += std::string(key) + ".";
    keys(*this);
    prefix_ = outer;
  }
  void hand_camera(std::string_view key, const HandCameraConfig& c) {
    const std::string k(key);
    if (!c.left.set && !c.right.set) put(key, "{}");
    for (const auto& [side, m] :
         {std::pair<const char*, const CameraMountConfig&>{"left", c.left}, {"right", c.right}}) {
      if (!m.set) continue;
      put(k + "." + side + ".xyz", list(m.xyz.data(), 3));
      put(k + "." + side + ".rpy", list(m.rpy.data(), 3));
    }
  }
  void security(std::string_view key, const DdsSecurityConfig& c) {
    const std::string k(key);
    put(k + ".enabled", c.enabled ? "true" : "false");
    // Empty paths are left out: an empty value is not valid YAML input for these keys.
    for (const auto& [name, value] :
         {std::pair<const char*, const std::string&>{"identity_ca", c.identity_ca},
          {"identity_certificate", c.identity_certificate},
          {"private_key", c.private_key},
          {"permissions_ca", c.permissions_ca},
          {"governance", c.governance},
          {"permissions", c.permissions},
          {"plugin_dir", c.plugin_dir}}) {
      if (!value.empty()) put(k + "." + name, value);
    }
  }

  std::vector<std::pair<std::string, std::string>> values;

 private:
  void put(std::string_view key, std::string text) {
    values.emplace_back(prefix_ + std::string(key), std::move(text));
  }
  std::string fmt(double v) const {
    std::ostringstream s;
    s.precision(precision_);
    s << v;
    return s.str();
  }
  std::string list(const double* v, std::size_t n) const {
    std::string s = "[";
    for (std::size_t i = 0; i < n; ++i) s += (i ? ", " : "") + fmt(v[i]);
    return s + "]";
  }

  int precision_;
  std::string prefix_;
};

std::vector<std::pair<std::string, std::string>> flatten(const Config& config, int precision) {
  Config c = config;  // the table takes its fields by reference
  Flatten f(precision);
  config_keys(f, c);
  return std::move(f.values);
}

// Whether the file itself sets section.key (a path it names is relative to it, not to its base).
bool own_key(const YamlNode& root, std::string_view section, std::string_view key) {
  for (const auto& [k, v] : root.map) {
    if (k != section) continue;
    for (const auto& [kk, vv] : v.map) {
      if (kk == key) return true;
    }
  }
  return false;
}

Config load_file(const std::string& path, std::vector<std::string>& chain) {
  const YamlNode root = parse_yaml_file(path);
  ConfigReader r(root, path, "");
  Config c;
  // `base: FILE`: that file's values first, this one's over them. A deployment's file then names
  // only what differs from etc/valved.yaml, and the tuning stays in one place.
  const bool has_base = r.has("base");
  if (has_base) {
    const std::string base = resolve(path, r.string("base"));
    std::error_code ec;
    const std::string id = fs::weakly_canonical(base, ec).string();
    if (std::find(chain.begin(), chain.end(), id) != chain.end())
      r.fail("base", "includes itself (" + base + ")");
    chain.push_back(id);
    std::error_code exists_ec;
    if (!fs::is_regular_file(base, exists_ec)) r.fail("base", "no such file: " + base);
    c = load_file(base, chain);
  }
  c.file = path;
  Reader v(r);
  config_keys(v, c);
  r.finish();

  // A path the base set was resolved against the base; one this file sets, against this file.
  auto resolve_own = [&](std::string_view section, std::string_view key, std::string& p) {
    if (!has_base || own_key(root, section, key)) p = resolve(path, p);
  };
  resolve_own("robot", "model", c.robot.model);
  resolve_own("backend", "scene", c.backend.scene);
  resolve_own("dds", "config", c.dds.config);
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

}  // namespace

Config load_config(const std::string& path) {
  std::error_code ec;
  std::vector<std::string> chain{fs::weakly_canonical(path, ec).string()};
  return load_file(path, chain);
}

std::vector<std::pair<std::string, std::string>> config_values(const Config& config) {
  return flatten(config, 17);
}

std::string to_yaml(const Config& c) {
  std::ostringstream o;
  o << "# effective configuration of " << c.file << "\n";
  std::vector<std::string> open;  // the sections the last key stood in
  for (const auto& [path, value] : flatten(c, 10)) {
    std::vector<std::string> parts;
    for (std::size_t b = 0, e; b <= path.size(); b = e + 1) {
      e = std::min(path.find('.', b), path.size());
      parts.push_back(path.substr(b, e - b));
    }
    const std::size_t depth = parts.size() - 1;
    std::size_t common = 0;
    while (common < open.size() && common < depth && open[common] == parts[common]) ++common;
    open.resize(common);
    for (std::size_t i = common; i < depth; ++i) {
      o << std::string(2 * i, ' ') << parts[i] << ":\n";
      open.push_back(parts[i]);
    }
    o << std::string(2 * depth, ' ') << parts.back() << ": " << value << "\n";
  }
  return o.str();
}

}  // namespace valved
