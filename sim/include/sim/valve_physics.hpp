#pragma once
/// Contact between the gripper and a handwheel, and how the wheel turns. The wheels turn freely
/// on their stems (as the paper's modified valves do, sec. 5.1): a wheel turns only when a
/// finger that is inside the wheel (between hub and rim, low enough to touch a spoke) presses
/// a spoke sideways, by rolling about the wheel axis or resting against it. Any other touch of a finger or
/// the palm with rim, spoke, hub or panel is a collision.
///
/// Gripper geometry, in the gripper frame (hand_to_gripper): the two fingers are capsules of
/// diameter finger_thickness whose inner faces sit at y = +-finger_width, from the endpoint
/// (z = 0) back to z = -finger_length; the palm is a capsule across the finger roots.

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "kinematics/robot_description.hpp"
#include "sim/scene.hpp"

namespace sim {

/// The gripper as collision capsules.
struct GripperGeometry {
  double finger_thickness = 0.012;  ///< [m] (paper sec. 5.1)
  double finger_width = 0.01725;    ///< inner face offset from the gripper axis [m]
  double finger_length = 0.11;      ///< [m]
  double palm_radius = 0.015;       ///< [m]

  static GripperGeometry from(const kinematics::RobotDescription& robot, const RobotSim& sim) noexcept;
};

/// kLink (an arm's links, in a contact of the two arms) is not one of the gripper's kGripperParts.
enum class GripperPart { kLeftFinger = 0, kRightFinger = 1, kPalm = 2, kLink = 3 };
inline constexpr int kGripperParts = 3;

/// kOtherArm (the two arms touching) is not one of the scene's kObstacles.
enum class Obstacle { kRim = 0, kSpoke = 1, kHub = 2, kPanel = 3, kOtherArm = 4 };
inline constexpr int kObstacles = 4;

const char* to_string(GripperPart p) noexcept;
const char* to_string(Obstacle o) noexcept;

/// A segment with a radius, in some frame.
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  ///< for a finger: its tip
  Eigen::Vector3d b = Eigen::Vector3d::Zero();  ///< for a finger: its root
  double radius = 0.0;
};

/// The gripper's capsules (left finger at +y, right finger at -y, palm) in frame F given
/// T_F_gripper. RT-safe.
std::array<Capsule, kGripperParts> gripper_capsules(const GripperGeometry& g,
                                                    const Eigen::Isometry3d& T_F_gripper) noexcept;

/// One touch found in a step.
struct Contact {
  GripperPart part = GripperPart::kPalm;
  Obstacle obstacle = Obstacle::kRim;
  double depth = 0.0;  ///< penetration [m]
};

/// What touching a wheel did in one step.
struct WheelTouch {
  std::array<Contact, 12> contacts{};  ///< collisions (never the pushes that turn the wheel)
  int count = 0;
  bool fingers_inside = false;  ///< both fingers between hub and rim, low enough to touch spokes
  double pushed = 0.0;          ///< wheel angle change this step [rad]
};

/// A gripper's contact memory with one wheel (one per arm and valve).
struct TouchState {
  bool fingers_inside = false;
  bool spoke_jammed = false;  ///< a finger landed on a spoke; no pushing until the gripper leaves
  bool has_roll = false;
  double roll = 0.0;  ///< gripper y about the wheel axis at the last step [rad]
};

/// Checks the gripper (pose in the valve frame) against one wheel at `wheel_angle`, turns the
/// wheel where fingers push spokes (updating `wheel_angle` and `state`), and returns the
/// collisions. RT-safe: no allocation.
WheelTouch touch_wheel(const Valve& valve, const GripperGeometry& g, const Eigen::Isometry3d& T_valve_gripper,
                       double& wheel_angle, TouchState& state) noexcept;

/// Contacts of the gripper (pose in the panel frame) with a panel (a 20 mm thick slab behind
/// its face). Returns the number written to `out` (at most 3). RT-safe.
int touch_panel(const Panel& panel, const GripperGeometry& g, const Eigen::Isometry3d& T_panel_gripper,
                std::array<Contact, kGripperParts>& out) noexcept;

/// Signed distance between two capsules (negative: overlapping) [m]. RT-safe.
double capsule_distance(const Capsule& c, const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                        double radius) noexcept;

}  // namespace sim
