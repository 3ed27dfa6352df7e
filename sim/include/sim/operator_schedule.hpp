#pragma once
/// The operator: which valve to light when, in what priority, with which turn. The world lights
/// one valve at a time (the paper's assumption A1), the highest-priority due command first, and
/// darkens it when the wheel has been turned as asked (or the command timed out). The runner
/// forwards each event to the controller as the operator's command.

#include "kinematics/direction.hpp"

namespace sim {

/// One line of a scene's schedule.
struct OperatorCommand {
  double at_s = 0.0;  ///< due at this simulated time [s]
  int valve = 0;      ///< flat valve index (see valve_index())
  int priority = 0;   ///< lower runs first among due commands
  kinematics::Direction direction = kinematics::Direction::kClockwise;
  double angle = 1.5707963267948966;  ///< magnitude of the turn [rad]
  double timeout_s = 300.0;           ///< lit this long without being done: darkened, counted failed
};

/// What the operator did, as the runner sees it.
struct OperatorEvent {
  enum class Kind {
    kLit,       ///< a valve lit up: the command to forward
    kDone,      ///< the lit valve was turned as asked and darkened
    kTimedOut,  ///< the lit valve was darkened undone
  };
  Kind kind = Kind::kLit;
  double time_s = 0.0;
  int command = 0;  ///< index into Scene::schedule
  OperatorCommand what;
};

/// Signed wheel angle a command asks for [rad]: cw is negative (valve frame z faces the viewer).
inline double signed_turn(const OperatorCommand& c) noexcept {
  return c.direction == kinematics::Direction::kClockwise ? -c.angle : c.angle;
}

}  // namespace sim
