#pragma once
/// The daemon's configuration (etc/valved.yaml) as plain typed structs: SI units (m, s, rad)
/// unless a name says otherwise, defaults as the paper gives them (Faria et al. 2015), every
/// value range-checked by load_config(). Relative paths in the file are resolved against the
/// directory of the file that names them.

#include <array>
#include <string>

namespace valved {

/// sec. 5.2: the kinematic controller, eqs. (11)-(15).
struct ControlConfig {
  double period_s = 0.02;          ///< control period (the paper: 20 ms)
  double kp = 0.8;                 ///< position gain [1/s], eq. (11)
  double ko = 0.7;                 ///< orientation gain [rad/s], eq. (11)
  double kj = 20.0;                ///< joint-limit avoidance gain, eq. (14)
  double damping_min = 1e-3;       ///< lower bound on lambda of eq. (12)
  double damping_max = 0.05;       ///< upper bound on lambda of eq. (12)
  double line_damping_max = 0.01;  ///< the same on straight lines (steps 6a, 6c)
  double line_kp = 0.8;            ///< position gain tracking a line [1/s]
  double plan_joint_speed = 1.0;   ///< fastest joint of a planned joint-space move [rad/s]
  double plan_retreat_m = 0.1;     ///< a planned joint-space move backs the gripper out this far first
  double arm_near_m = 0.3;  ///< moves out along the gripper axis stop closing on the other arm inside this
  double arm_keep_out_m = 0.15;    ///< a planned joint-space move keeps the arms' centre lines this far apart
  double arm_guard_m = 0.11;       ///< no command brings the arms' centre lines closer than this
  double swing_s0_rad = 1.5;       ///< a joint-space move swinging s0 further goes lifted and folded ...
  double swing_s1_rad = -1.9;      ///< ... the upper arm lifted to this s1 ...
  double swing_e1_rad = 2.0;       ///< ... and the elbow bent to at least this e1
  double joint_speed_limit = 1.0;  ///< |qdot| cap [rad/s], below the URDF limits
  double joint_limit_margin = 0.02;           ///< stay this far inside position limits [rad]
  double max_measurement_age_s = 0.3;         ///< older vision results never move the arm
  double robot_state_timeout_s = 0.1;         ///< no joint reading for this long: fault
  int overrun_fault_count = 5;                ///< consecutive overruns that raise a fault
  double position_tolerance_m = 0.001;        ///< "converged" position error
  double orientation_tolerance_rad = 0.0035;  ///< "converged" orientation error (0.2 deg)
  double min_speed_m_s = 0.0;            ///< regulation's speed floor above tolerance (0: eq. (11) alone)
  double min_angular_speed_rad_s = 0.0;  ///< ... and its angular one
  double joint_accel_limit = 6.0;        ///< commands ramp at most this fast [rad/s^2]
  double stall_timeout_s = 4.0;          ///< no progress toward a pose this long: unreachable
  double vision_down_s = 2.0;            ///< an active camera silent this long is reported as a fault
};

/// Pinhole intrinsics with OpenCV's radial/tangential distortion (k1 k2 p1 p2 k3).
struct CameraConfig {
  bool enabled = true;
  std::string device = "sim";  ///< "sim", or an OpenCV capture source (index or URL)
  int width = 1280;
  int height = 800;
  double fps = 20.0;
  double fx = 402.3;
  double fy = 402.3;
  double cx = 669.6;
  double cy = 404.3;
  std::array<double, 5> distortion{0.0, 0.0, 0.0, 0.0, 0.0};
};

struct CamerasConfig {
  CameraConfig head;
  CameraConfig left_hand;
  CameraConfig right_hand;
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
  double led_square_side_m = 0.0707;   ///< side of the square the four LEDs form
  double track_window_scale = 2.0;     ///< tracking window = this x the LEDs' bounding box
  double led_front_m = 0.006;          ///< LEDs stand this far in front of the wheel's mid-plane
  double square_tolerance = 0.25;      ///< metric misfit of four LEDs accepted as the square (hand cameras)
  double head_square_tolerance = 0.6;  ///< the same for the head camera, whose square is ~35 px across
  std::string wheel_plane = "rim";     ///< hand cameras: "rim" (plane and centre from the rim) or "leds"
  double rim_radius_m = 0.055;         ///< rim centre-line radius
  double rim_thickness_m = 0.008;      ///< rim width seen face-on
  std::array<double, 3> rim_bgr{40.0, 50.0, 160.0};  ///< rim paint (B, G, R); must not be grey
};

/// sec. 4: the operating procedure.
struct ProcedureConfig {
  double head_sweep_min_rad = -1.3;  ///< head search range (the head's limits are +-1.396)
  double head_sweep_max_rad = 1.3;
  double head_speed_rad_s = 0.4;
  std::array<double, 2> roi_band{0.4, 0.6};  ///< region R of Fig. 8, fraction of image width
  double looking_radius_m = 0.65;            ///< r of p_l
  double looking_height_m = 0.45;            ///< z_l of p_l
  double looking_pitch_rad = 0.9;            ///< the looking camera's view tilted down by this
  double zoom_distance_m = 0.25;             ///< d
  double zoom_frontal_weight = 0.5;          ///< step 3 view: 0 along the line of sight, 1 along the normal
  double retreat_beyond_m = 0.1;             ///< step 2 from beyond r plus this: straight in to r first
  double zoom_via_m = 0.15;                  ///< step 3 first goes to d plus this on its view axis
  double filter_gate_rad = 1.3;              ///< drop |alpha|, |beta| above this
  double filter_sigmas = 2.0;                ///< drop estimates beyond this many sigma
  int samples_per_estimate = 20;
  double t_wait_s = 10.0;  ///< T_wait
  double occlusion_timeout_s = 5.0;
  double approach_margin_m = 0.01;  ///< security value subtracted from d_t
  double default_turn_deg = 90.0;
  std::string default_direction = "cw";  ///< "cw" or "ccw"
  double step_timeout_s = 60.0;          ///< any single step taking longer is a failure
  double centring_tolerance_m = 0.004;   ///< step 3: lateral offset in the camera frame that is "centred"
  double zoom_limit_factor = 1.5;        ///< step 3 short of d by reach: estimate within this times d
  double search_shift_s = 1.5;           ///< step 2: nothing seen this long: look from beside the pose
  double search_shift_m = 0.08;          ///< step 2: that far across the bearing (3/4 of it up, down)
  double reach_check_after_s = 1.0;      ///< step 3: both arms' reach for steps 5-6 checked this late
  double reach_good_margin = 0.05;       ///< step 3: less joint-limit margin: the other arm if it has this
  double return_backoff_m = 0.1;         ///< step 6d: back off this far before the joint-space return
  int refine_samples = 5;                ///< step 5: centre re-measured this many frames at the standoff
  double approach_standoff_m = 0.15;     ///< step 5: gripper endpoint to the wheel plane before the line
  double insertion_depth_m = 0.035;      ///< step 6: fingertips past the wheel plane (less the margin)
  double approach_speed_m_s = 0.05;
  double approach_servo_gain = 0.3;    ///< step 6a: fraction of the seen lateral error taken per frame
  double approach_servo_max_m = 0.01;  ///< step 6a: largest servo correction of the line's end
  double turn_speed_rad_s = 0.5;
  double turn_play_deg = 12.0;         ///< extra turn taking up the fingers' play between the spokes
  double max_turn_extra_deg = 9.0;     ///< at most this much more turn when the LEDs say the wheel fell short
  double turn_verify_short_deg = 8.0;  ///< step 6c: seen this far short from the standoff, in again (0: off)
  double switched_off_s = 1.0;         ///< steps 5-6: no LEDs this long = the valve was switched off
  int max_search_attempts = 3;         ///< Head Search restarts before a job fails
  double park_backoff_m = 0.2;         ///< parking from near a wheel: the gripper backs out this far first
  /// Where the idle arm waits, out of the working arm's way [rad] (left, right arm).
  std::array<double, 7> park_left_rad{0.6, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0};
  std::array<double, 7> park_right_rad{-0.6, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0};
  int spoke_count = 4;  ///< the wheel type: spokes, and the LEDs' angle from them
  double led_spoke_offset_rad = 0.0;
  int panels = 2;  ///< valid operator names are PANEL/VALVE in 1..panels, 1..valves
  int valves_per_panel = 4;
  double max_turn_deg = 360.0;
};

struct RobotConfig {
  std::string model = "robot/baxter.yaml";  ///< resolved to an absolute path by load_config
};

struct BackendConfig {
  std::string kind = "sim";                 ///< "sim" (default) or "dds"
  std::string scene = "scenes/paper.yaml";  ///< sim: resolved path of the scene file
  long seed = 1;
  double time_scale = 1.0;  ///< sim: simulated seconds per wall second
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
  CamerasConfig cameras;
  HandCameraConfig hand_camera;
  VisionConfig vision;
  ProcedureConfig procedure;
  RobotConfig robot;
  BackendConfig backend;
  DdsConfig dds;
  RtConfig rt;
};

/// Loads and validates a config file; throws ConfigError naming file, line and key.
Config load_config(const std::string& path);

/// The effective configuration as YAML (every value, defaults included).
std::string to_yaml(const Config& config);

}  // namespace valved
