#pragma once
/// sim::Scene: what stands in front of the simulated robot, as plain data (loaded from
/// etc/scenes/*.yaml by the daemon's scene loader). Task panels carry valves; each valve is a
/// handwheel (rim, hub, spokes) with four LEDs; lights and reflections distract the cameras;
/// haze and noise degrade them; an operator schedule says which valve to turn when; model
/// errors make the true robot differ from the nominal one the controller uses.
///
/// Frames. Base = Baxter base/torso (x forward, y left, z up). Panel frame: origin at the centre
/// of the front face, z = the face's outward normal, y = up along the face, x = y cross z (to
/// the right as seen from the front). Valve frame: origin at the wheel centre in the rim's
/// mid-plane, z = the wheel axis pointing out of the panel (towards whoever turns it), x along
/// the first spoke at wheel angle 0. Positive wheel angles turn about +z, i.e. counter-clockwise
/// as seen from the front; "cw" is a negative turn.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/appearance.hpp"
#include "sim/model_errors.hpp"
#include "sim/operator_schedule.hpp"

namespace sim {

/// A handwheel valve as mounted on its panel.
struct Valve {
  std::string name;                                    ///< unique within its panel
  Eigen::Vector2d at_panel = Eigen::Vector2d::Zero();  ///< wheel centre on the panel (x, y) [m]
  double standoff = 0.08;  ///< panel face -> wheel mid-plane along the panel normal [m]
  Eigen::Vector2d tilt = Eigen::Vector2d::Zero();  ///< wheel axis tilt about panel x, then y [rad]
  double spoke_angle0 = 0.0;     ///< first spoke's angle from the valve x at wheel angle 0 [rad]
  double rim_radius = 0.055;     ///< rim centre-line radius [m] (paper: 55 mm)
  double rim_thickness = 0.008;  ///< rim tube diameter [m]
  double hub_radius = 0.010;     ///< hub (and stem) radius [m]
  double hub_front = 0.010;      ///< hub face in front of the mid-plane [m]
  int spoke_count = 4;
  double spoke_width = 0.008;              ///< spoke bar diameter [m]
  Eigen::Vector3d bgr{60.0, 60.0, 170.0};  ///< wheel paint, 0..255
  /// LED centres in the valve frame at wheel angle 0 (nominal + placement error) [m].
  std::array<Eigen::Vector3d, 4> leds{};
};

/// A flat task panel with its valves.
struct Panel {
  std::string name;
  Eigen::Isometry3d T_base_panel = Eigen::Isometry3d::Identity();
  double width = 0.6;   ///< along panel x [m]
  double height = 0.6;  ///< along panel y [m]
  Eigen::Vector3d bgr{150.0, 150.0, 150.0};
  std::vector<Valve> valves;
};

/// The LEDs every wheel carries (placement per valve in Valve::leds).
struct LedSpec {
  double radius_on_wheel = 0.050;  ///< distance of each LED from the wheel centre [m]
  double angle0 = 0.0;             ///< first LED's angle from the first spoke [rad] (0: on the spokes)
  double front = 0.006;            ///< LED in front of the rim mid-plane [m]
  double led_radius = 0.004;       ///< emitting disc radius [m]
  Eigen::Vector3d bgr{40.0, 40.0, 255.0};  ///< lit colour (the halo's hue)
  double intensity = 1.0;                  ///< lit brightness, 1 = saturating core
  double placement_error = 0.0;            ///< per-axis sigma of in-plane LED placement error [m]
};

/// A light that is not an LED of a valve (a lamp, an indicator): a distractor.
struct DistractorLight {
  Eigen::Vector3d p_base = Eigen::Vector3d::Zero();  ///< [m]
  double radius = 0.01;                              ///< [m]
  Eigen::Vector3d bgr{255.0, 255.0, 255.0};
  double intensity = 1.0;
};

/// A specular highlight on a panel (it moves with the viewer in reality; here fixed).
struct Reflection {
  int panel = 0;                                       ///< index into Scene::panels
  Eigen::Vector2d at_panel = Eigen::Vector2d::Zero();  ///< [m]
  double radius = 0.02;                                ///< half-size across the glare [m]
  double elongation = 1.0;                             ///< length / width (1: a round spot)
  double angle = 0.0;                                  ///< long axis in the image, from +u to +v [rad]
  Eigen::Vector3d bgr{255.0, 255.0, 255.0};
  double intensity = 0.8;  ///< peak, 1 = saturating
};

/// Image-degrading conditions shared by every camera.
struct Conditions {
  double ambient = 0.6;                           ///< scene illumination scale, 0..1
  Eigen::Vector3d light_dir_base{0.3, 0.0, 1.0};  ///< towards the key light
  double exposure = 1.0;                          ///< camera gain on everything
  double noise_sigma = 2.0;                       ///< sensor noise, grey levels
  double blur_sigma_px = 0.0;                     ///< optical blur
  double haze = 0.0;                              ///< 0..1: fraction of light lost per metre to smoke/steam
  Eigen::Vector3d haze_bgr{200.0, 200.0, 200.0};
  Eigen::Vector3d background_bgr{70.0, 75.0, 80.0};
};

/// Ranges each trial's seed draws the scene from (see randomize_scene()); uniform +- values.
struct Randomization {
  double panel_position = 0.0;  ///< each panel's centre, per axis [m]
  double panel_yaw = 0.0;       ///< each panel about base z [rad]
  double valve_position = 0.0;  ///< each valve on its panel, per axis [m]
  double valve_tilt = 0.0;      ///< each valve's tilt, per axis [rad]
  double spoke_angle = 0.0;     ///< each wheel's spoke phase [rad]
};

/// The simulated robot's truth: actuators, encoders, model errors, gripper geometry.
struct RobotSim {
  double actuator_lag_s = 0.05;    ///< first-order lag from commanded to actual joint velocity
  double command_timeout_s = 0.2;  ///< no velocity command for this long: the joints stop
  double encoder_noise = 2e-4;     ///< joint reading noise sigma [rad]
  double internal_step_s = 0.001;  ///< integration step [s]
  ModelErrors errors;              ///< true robot vs nominal description
  double finger_length = 0.11;     ///< fingers extend back from the gripper endpoint [m]
  double palm_radius = 0.015;      ///< the gripper body at the finger roots, as a capsule [m]
  /// The arms' links as capsules of this radius about their centre lines (s1, e1, w1, fingertips):
  /// closer than twice it, the two arms touch [m].
  double arm_radius = 0.05;
  std::array<double, 7> start_q{};  ///< both arms' start posture (the right arm mirrored) [rad]
  double start_head_pan = 0.0;      ///< [rad]
};

/// From a frame's exposure to its result reaching the controller: the camera's transport (its
/// driver, USB or the robot's image topic) and the vision thread's work. Drawn per frame, a
/// log-normal above min_s through median_s and p95_s (all equal: a fixed delay; all 0: none).
/// What the lock-step runner delays results by; a real-time run has its own.
struct FrameLatency {
  double min_s = 0.020;
  double median_s = 0.040;
  double p95_s = 0.070;
};

struct Scene {
  std::string name;
  std::vector<Panel> panels;
  LedSpec leds;
  std::vector<DistractorLight> lights;
  std::vector<Reflection> reflections;
  Conditions conditions;
  Appearance appearance;  ///< how the cameras draw it (defaults: the renderer's original look)
  FrameLatency latency;
  Randomization randomize;
  RobotSim robot;
  std::vector<OperatorCommand> schedule;  ///< in the file's order
  double angle_tolerance = 0.1745;        ///< a turn counts as done within this [rad]
};

/// Valve frame in its panel's frame: Trans(at, standoff) * Rx(tilt.x) * Ry(tilt.y).
Eigen::Isometry3d panel_to_valve(const Valve& valve);

/// Nominal LED centres (no placement error) of a valve in its frame at wheel angle 0 [m].
std::array<Eigen::Vector3d, 4> nominal_leds(const Valve& valve, const LedSpec& spec);

/// A valve's name as the schedule and reports use it: "panel/valve".
std::string qualified_name(const Scene& scene, int panel, int valve);

/// Flat index of a valve over all panels in order; -1 when there is no such valve.
int valve_index(const Scene& scene, const std::string& qualified);

/// Number of valves over all panels.
int valve_count(const Scene& scene);

}  // namespace sim
