#pragma once
/// sim::SceneFamily: ranges a trial's scene is drawn from by its seed (loaded from
/// etc/scenes/families/*.yaml by the daemon's scene loader), on top of a base scene that gives
/// what is not drawn (the wheel's geometry, the robot, camera latency). A draw places 1-3 panels
/// in an arc in front of the robot, 1-4 valves anywhere on each, tilted and turned, LEDs of one
/// colour with placement error, haze, noise and blur, lamps, LED-like lights and glare; then
/// keeps only the valves the robot can do the whole job on and the head can see
/// (sim/task_check.hpp), and picks the one the operator lights.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinematics/direction.hpp"
#include "kinematics/robot_description.hpp"
#include "sim/scene.hpp"
#include "sim/task_check.hpp"

namespace sim {

/// A closed interval a value is drawn from uniformly.
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
};

struct IntInterval {
  int lo = 0;
  int hi = 0;
};

/// An LED colour a family may light its wheels with.
struct LedColour {
  std::string name;  ///< "green", "red", "white", "amber" (how results are grouped)
  Eigen::Vector3d bgr{60.0, 255.0, 60.0};
};

struct SceneFamily {
  std::string name;
  Scene base;  ///< what is not drawn; its panels, lights, reflections and schedule are replaced
  // Panels, in an arc around the base z axis, each facing the robot before its yaw.
  IntInterval panel_count{1, 3};
  Interval panel_azimuth{-1.22, 1.22};  ///< [rad], 0 straight ahead, positive to the left
  Interval panel_distance{0.70, 0.95};  ///< panel centre from the base z axis [m]
  Interval panel_height{-0.05, 0.35};   ///< panel centre height in the base frame [m]
  Interval panel_yaw{-0.26, 0.26};      ///< about z, from facing the robot [rad]
  Eigen::Vector2d panel_size{0.60, 0.50};
  double panel_gap_m = 0.05;  ///< panels' edges at least this far apart
  // Valves on each panel.
  IntInterval valves_per_panel{1, 4};
  Interval valve_tilt{-0.70, 0.70};  ///< about panel x and y, each drawn [rad]
  IntInterval spoke_count{4, 4};
  double valve_spacing_m = 0.17;  ///< wheel centres on a panel at least this far apart
  // LEDs.
  std::vector<LedColour> led_colours;    ///< one drawn per trial for every wheel (empty: the base's)
  Interval placement_error{0.0, 0.003};  ///< per-axis sigma [m]
  // Conditions.
  Interval haze{0.0, 0.2};
  Interval noise_sigma{1.0, 5.0};
  Interval blur_sigma_px{0.0, 1.2};
  Interval ambient{0.45, 0.7};
  Interval exposure{0.9, 1.2};
  // Distractors, counts per trial.
  IntInterval lamps{0, 3};               ///< bright lights around and above the panels
  IntInterval panel_lights{0, 3};        ///< LED-sized lights of the LEDs' colour on the panels' faces
  IntInterval glare_streaks{0, 3};       ///< specular streaks near wheels
  Interval model_error_scale{0.0, 1.5};  ///< times the base scene's robot model errors
  // The job.
  double turn_rad = M_PI / 2;  ///< what the operator asks
  TaskCheckParams check;       ///< the exclusion test (its turn_rad is set from turn_rad)
};

/// What a draw was, for the trial's report (the lit valve's conditions are in the scene).
struct FamilyDraw {
  Scene scene;      ///< with one scheduled command: the target, lit at t = 0
  int target = -1;  ///< flat valve index of the lit valve
  kinematics::Direction direction = kinematics::Direction::kClockwise;
  std::string led_colour;  ///< the drawn colour's name
  int drawn_valves = 0;    ///< placed before the task check
  int excluded_unreachable = 0;
  int excluded_unseen = 0;
};

/// Draws trial `seed`'s scene. Deterministic per seed. Redraws (within a bound) until some valve
/// survives the task check; throws std::runtime_error when none does, naming the family.
FamilyDraw draw_scene(const SceneFamily& family, const kinematics::RobotDescription& robot,
                      std::uint64_t seed);

}  // namespace sim
