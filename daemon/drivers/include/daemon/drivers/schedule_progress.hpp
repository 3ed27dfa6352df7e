#pragma once
/// valved::ScheduleProgress: how far an operator's schedule of jobs got, as a backend that knows
/// the truth (the simulator's) reports it to the daemon's demo mode. Plain data, no simulator.

namespace valved {

/// How far the scene's operator schedule got (ground truth; status thread only).
struct ScheduleProgress {
  int rounds = 0;                             ///< restarts of a looping schedule (the counts sum every round)
  int total = 0;                              ///< schedule commands
  int done = 0;                               ///< turned as asked
  int timed_out = 0;                          ///< darkened undone
  int lit = 0;                                ///< lit so far
  int collisions = 0;                         ///< contact onsets of either arm with anything, since the start
  bool arms_at_rest = false;                  ///< every joint of both arms slower than kRestSpeed
  static constexpr double kRestSpeed = 0.02;  ///< [rad/s], as the lock-step judge's
};

}  // namespace valved
