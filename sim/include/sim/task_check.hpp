#pragma once
/// Whether the robot can do the whole job on one valve, decided before a trial from the nominal
/// model: some arm can hold the gripper at the standoff on the wheel axis, go in along the line,
/// turn the wheel all the way and come back out, every posture inside its joint limits less a
/// margin (task_reachable); and the head camera sees the lit LEDs at some pan of its sweep
/// (head_sees). A scene family draws only valves that pass both (sim/scene_family.hpp).

#include <cmath>

#include "kinematics/direction.hpp"
#include "kinematics/robot_description.hpp"
#include "kinematics/types.hpp"
#include "sim/scene.hpp"
#include "vision/camera_model.hpp"

namespace sim {

struct TaskCheckParams {
  double standoff_m = 0.15;          ///< gripper endpoint to the wheel plane before the line
  double insertion_depth_m = 0.035;  ///< fingertips past the wheel plane at the end of the line
  double turn_rad = M_PI / 2;        ///< the asked turn
  double turn_margin_rad = 0.35;     ///< beyond it: the fingers' play and a short turn made up
  double joint_margin_rad = 0.05;    ///< every posture this far inside the joint limits
  double head_sweep_min_rad = -1.3;  ///< the head's sweep (fsm::MachineParams)
  double head_sweep_max_rad = 1.3;
  vision::CameraModel head_camera;   ///< head camera intrinsics
  double image_margin_px = 20.0;     ///< every LED this far inside the head image
  double min_led_spacing_px = 6.0;   ///< neighbouring LEDs at least this far apart in the head image
  double max_view_angle_rad = 1.22;  ///< wheel normal within this of the line to the head camera
};

/// Why a valve is not in a drawn scene.
enum class TaskVerdict {
  kOk,
  kUnreachable,  ///< no arm does standoff, line, the full turn and retract within its limits
  kUnseen,       ///< the head camera does not see the four LEDs at any pan of its sweep
};

const char* to_string(TaskVerdict v) noexcept;

/// True when `side`'s arm, from its neutral posture, reaches the standoff, the end of the line and
/// every roll of the turn in `direction` (and back), for one of the grips between two spokes.
bool task_reachable(const kinematics::RobotDescription& robot, kinematics::Side side, const Valve& valve,
                    const Eigen::Isometry3d& T_base_valve, kinematics::Direction direction,
                    const TaskCheckParams& params);

/// True when, at some pan of the sweep, the four LEDs project inside the head image with the
/// margin, far enough apart to be told apart, on a wheel facing the camera.
bool head_sees(const kinematics::RobotDescription& robot, const Valve& valve,
               const Eigen::Isometry3d& T_base_valve, const TaskCheckParams& params);

/// Both checks (either arm for the reach).
TaskVerdict check_task(const kinematics::RobotDescription& robot, const Valve& valve,
                       const Eigen::Isometry3d& T_base_valve, kinematics::Direction direction,
                       const TaskCheckParams& params);

}  // namespace sim
