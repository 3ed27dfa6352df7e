#pragma once
/// Judging one operator command's trial against the ground truth: the target valve turned by
/// the commanded angle (within the scene's tolerance) in the commanded direction, no collision of
/// either arm with anything at any time from the start of the command's window (the trial's
/// start, or the judgement of the command before it) until now, and the arm back, at rest, at its
/// looking position. Whether the controller reported the job done is the runner's to add.

#include <string>

#include <Eigen/Core>

#include "sim/world.hpp"

namespace sim {

struct TrialCriteria {
  double looking_tolerance = 0.03;  ///< true hand vs the looking position [m] (covers model error)
  double rest_speed = 0.02;         ///< every joint slower than this counts as at rest [rad/s]
  double window_start_s = 0.0;      ///< collisions count from here to now [s] (simulated time)
};

struct TrialVerdict {
  bool success = false;
  bool turned = false;           ///< by the commanded angle within the tolerance
  bool right_direction = false;  ///< the turn's sign is the commanded one
  bool collision_free = false;
  bool returned = false;              ///< at rest at the looking position
  double turned_angle = 0.0;          ///< signed turn while the command was lit [rad]
  double expected_angle = 0.0;        ///< signed_turn(command) [rad]
  int collisions = 0;                 ///< contact onsets in the window, either arm, any state
  double first_collision_s = -1.0;    ///< the first of them (-1: none)
  bool collision_after_turn = false;  ///< it came after the wheel was turned (the operator's "done")
  double hand_distance = 0.0;         ///< true hand to the looking position [m]
  std::string reason;                 ///< empty on success, else the first failure in words
};

/// Judges schedule command `command` now. `side` is the arm that did it; `p_looking_base` its
/// looking position p_l (sec. 4), where the hand (the paper's F_e) should be at the end.
TrialVerdict judge_trial(const World& world, int command, Side side, const Eigen::Vector3d& p_looking_base,
                         const TrialCriteria& criteria = {});

}  // namespace sim
