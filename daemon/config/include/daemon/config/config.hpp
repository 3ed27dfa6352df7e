#pragma once
/// The daemon's configuration (etc/valved.yaml) as typed structs: SI units (m, s, rad) unless a
/// name says otherwise, every value range-checked by load_config(). Where a section configures a
/// module, its struct is that module's parameter struct (kinematics::ControllerParams,
/// fsm::CoreParams, fsm::MachineParams, vision::CameraModel), extended by the keys only the
/// daemon reads: load_config() writes each key into its field through one key table (config.cpp),
/// and the struct initialisers are the one set of defaults (the paper's where it gives them, Faria
/// et al. 2015). Relative paths in the file are resolved against the directory of the file that
/// names them.

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "fsm/control_core.hpp"
#include "fsm/params.hpp"
#include "kinematics/controller_params.hpp"
#include "vision/camera_model.hpp"

namespace valved {

/// sec. 5.2 and the control core: the `control:` section. The kinematic controller's keys
/// (eqs. (11)-(15): period_s, kp, ko, kj, damping_*, joint_*, *_tolerance_*, min_*speed*) are
/// kinematics::ControllerParams itself; the control core's own (timeouts, line tracking, planned
/// moves, the arms' clearance) are Config::core. This adds the one key only the RT driver reads.
struct ControlConfig : kinematics::ControllerParams {
  int overrun_fault_count = 5;  ///< consecutive overruns that raise a fault
};

/// A camera: vision::CameraModel (pinhole intrinsics with OpenCV's radial/tangential distortion,
/// k1 k2 p1 p2 k3; the paper's calibration by default) and how the daemon opens it.
struct CameraConfig : vision::CameraModel {
  bool enabled = true;
  /// "sim", "dds" (sensor_msgs Image_ on `topic`), or an OpenCV capture source (index or URL)
  std::string device = "sim";
  double fps = 20.0;
  std::string topic;  ///< device dds: the image topic (Baxter's, CamerasConfig's defaults)

  static CameraConfig on_topic(std::string topic) {
    CameraConfig c;
    c.topic = std::move(topic);
    return c;
  }
};

struct CamerasConfig {
  CameraConfig head = CameraConfig::on_topic("rt/cameras/head_camera/image");
  CameraConfig left_hand = CameraConfig::on_topic("rt/cameras/left_hand_camera/image");
  CameraConfig right_hand = CameraConfig::on_topic("rt/cameras/right_hand_camera/image");
  /// Where the daemon publishes which cameras it wants streamed (device dds; Baxter streams two
  /// at most): valved_msgs CameraRequest_, see daemon/backends/camera/camera_request.hpp.
  std::string request_topic = "rt/valved/camera_request";
  /// The three cameras' models in fsm::CameraId order: head, left hand, right hand.
  std::array<vision::CameraModel, 3> models() const { return {head, left_hand, right_hand}; }
};

/// Where a hand camera sits on its hand: the hand -> camera optical frame of the robot model
/// (`hand_to_camera` in robot/baxter.yaml), replaced here after a camera calibration. It is the
/// one source of the camera's pose for the controller (R_bc = R_be R_ec of sec. 4, the offsets
/// of eq. (5)) and for the simulator's camera.
struct CameraMountConfig {
  bool set = false;             ///< false: the robot model's numbers stand
  std::array<double, 3> xyz{};  ///< [m], in the hand frame
  std::array<double, 3> rpy{};  ///< [rad], fixed-axis roll, pitch, yaw (URDF)
};

struct HandCameraConfig {
  CameraMountConfig left;
  CameraMountConfig right;
};

/// sec. 3.1 and 3.2.
struct VisionConfig {
  std::string detector = "fast";  ///< "fast" or "paper"
  std::string pose = "ippe";      ///< "ippe" (default) or "posit" (the paper's coplanar method)
  double canny_low = 100.0;       ///< mu_1
  double canny_high = 200.0;      ///< mu_2
  double led_radius_min_px = 1.5;
  double led_radius_max_px = 40.0;
  double min_solidity = 0.8;
  double led_square_side_m = 0.0707;  ///< side of the square the four LEDs form
  double track_window_scale = 2.0;    ///< tracking window = this x the LEDs' bounding box
  double led_front_m = 0.006;         ///< LEDs stand this far in front of the wheel's mid-plane
  /// Metric misfit of four LEDs accepted as the square on the hand cameras: looser than the
  /// detector's own 0.25 (vision::LedDetectorParams) for the LEDs' placement errors on a wheel.
  double square_tolerance = 0.4;
  double head_square_tolerance = 0.6;  ///< the same for the head camera, whose square is ~35 px across
  std::string wheel_plane = "rim";     ///< hand cameras: "rim" (plane and centre from the rim) or "leds"
  double rim_radius_m = 0.055;         ///< rim centre-line radius
  double rim_thickness_m = 0.008;      ///< rim width seen face-on
  std::array<double, 3> rim_bgr{40.0, 50.0, 160.0};  ///< rim paint (B, G, R); must not be grey
};

/// sec. 4: the `procedure:` section. The operating procedure's parameters are fsm::MachineParams
/// itself (the file gives the turn_*_deg keys in degrees; park_left_rad and park_right_rad are
/// park_q); this adds the keys the daemon reads around the machine.
struct ProcedureConfig : fsm::MachineParams {
  std::array<double, 2> roi_band{0.4, 0.6};  ///< region R of Fig. 8, fraction of image width
  double default_turn_deg = 90.0;            ///< an operator's target without an angle (valvectl)
  std::string default_direction = "cw";      ///< ... or a direction: "cw" or "ccw"
  /// Largest accepted turn [deg]: the DDS command rules' and, as max_turn_rad, the machine's
  /// (to_core_params; the inherited max_turn_rad is not read here).
  double max_turn_deg = 360.0;
  /// A real robot's operator names: PANEL 1..panels, VALVE 1..valves_per_panel on each (the
  /// machine's ValveLayout, to_core_params; a scene gives its own).
  int panels = 2;
  int valves_per_panel = 4;
};

struct RobotConfig {
  std::string model = "robot/baxter.yaml";  ///< resolved to an absolute path by load_config
};

/// backend.topics: the robot's DDS topics (kind dds), Baxter's through a ROS 2 bridge by default
/// (docs/dds-robot.md).
struct RobotTopicsConfig {
  std::string joint_states = "rt/robot/joint_states";             ///< sensor_msgs JointState_, in
  std::string left_command = "rt/robot/limb/left/joint_command";  ///< JointCommand_, out
  std::string right_command = "rt/robot/limb/right/joint_command";
  std::string head_command = "rt/robot/head/command_head_pan";  ///< HeadPanCommand_, out
  std::string head_state = "rt/robot/head/head_state";          ///< HeadState_, in
  std::string robot_state = "rt/robot/state";                   ///< AssemblyState_, in
};

struct BackendConfig {
  std::string kind = "sim";                 ///< "sim" (default) or "dds"
  std::string scene = "scenes/paper.yaml";  ///< sim: resolved path of the scene file
  long seed = 1;
  double time_scale = 1.0;   ///< sim: simulated seconds per wall second
  RobotTopicsConfig topics;  ///< dds: the robot's topics
};

/// OMG DDS Security (Cyclone's builtin PKI-DH authentication, access control and AES-GCM
/// plugins). When enabled, every participant valved and valvectl create carries these documents
/// in its QoS; load_config resolves every path and checks that each file exists.
struct DdsSecurityConfig {
  bool enabled = false;
  std::string identity_ca;           ///< X.509 PEM of the CA that signs every identity
  std::string identity_certificate;  ///< this participant's certificate (PEM), signed by identity_ca
  std::string private_key;           ///< its private key (PEM, unencrypted)
  std::string permissions_ca;        ///< X.509 PEM of the CA that signs governance and permissions
  std::string governance;            ///< signed governance document (S/MIME, .p7s)
  std::string permissions;           ///< signed permissions document (S/MIME, .p7s)
  std::string plugin_dir;            ///< where libdds_security_*.so are; empty: beside libddsc
};

struct DdsConfig {
  int domain_id = 0;
  std::string config = "cyclonedds-loopback.xml";  ///< resolved path of the Cyclone XML
  std::string robot_id = "baxter";
  double status_rate_hz = 50.0;
  DdsSecurityConfig security;
};

struct RtConfig {
  std::string policy = "try";  ///< "enforce": refuse to run without RT; "try": report and go on
  int priority = 80;           ///< SCHED_FIFO priority
  int cpu = -1;                ///< CPU to pin the control thread to; -1: none
  bool lock_memory = true;     ///< mlockall
  bool isolate = true;         ///< with cpu >= 0: the daemon's other threads kept off that CPU
  bool idle_poll = false;      ///< with cpu >= 0: that CPU kept from halting between cycles (rt::IdlePoller)
};

struct Config {
  std::string file;  ///< the file this came from
  ControlConfig control;
  /// The control core's own keys of the `control:` section (max_measurement_age_s,
  /// robot_state_timeout_s, vision_down_s, joint_accel_limit, stall_timeout_s, line_damping_max,
  /// line_kp, plan_retreat_m, plan_joint_speed, arm_near_m, arm_keep_out_m, arm_guard_m,
  /// swing_*_rad). Its control and machine are control and procedure (to_core_params).
  fsm::CoreParams core;
  CamerasConfig cameras;
  HandCameraConfig hand_camera;
  VisionConfig vision;
  ProcedureConfig procedure;
  RobotConfig robot;
  BackendConfig backend;
  DdsConfig dds;
  RtConfig rt;
};

/// Loads and validates a config file; throws ConfigError naming file, line and key. A key the
/// file leaves out keeps its field's initialiser: those are the defaults, the only ones. With
/// `base: FILE` (relative to this file) the file starts from FILE's values instead and sets its
/// own keys over them (a base may have a base; one that leads back is an error).
Config load_config(const std::string& path);

/// The effective configuration as YAML (every value, defaults included).
std::string to_yaml(const Config& config);

/// Every key of the file format with its value in `config` (round-trip precision), in file order:
/// {"control.kp", "0.80000000000000004"}, ... Paths as they are in `config`; empty security paths
/// and an unset hand camera mount are left out, as to_yaml leaves them out.
std::vector<std::pair<std::string, std::string>> config_values(const Config& config);

}  // namespace valved
