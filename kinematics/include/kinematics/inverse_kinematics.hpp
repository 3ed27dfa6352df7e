#pragma once
/// Position inverse kinematics of one arm: joint angles that put a tool frame at a target pose,
/// inside the joint limits. The DLS servo of control_law.hpp is local: it follows the error
/// gradient from the current posture and stalls when a joint (typically w0) runs into its limit,
/// although the same pose is reachable on the other wrist branch or with another elbow. These
/// solvers find such a posture first, so the servo can be aimed at it.
///
/// The iteration is Levenberg-Marquardt in Sugihara's form (Sugihara 2011, "Solvability-
/// unconcerned inverse kinematics by the Levenberg-Marquardt method"):
///
///   dq = J^T (J J^T + (E + mu) I6)^-1 e,    E = |e|^2 / 2
///   e = [p_d - p; L * 2 e_o],  J = [J_v; L * J_w]
///
/// with e_o the quaternion error of eq. (8) (2 e_o is the rotation vector to first order, which
/// keeps Newton's quadratic convergence), L a length that makes metres and radians comparable,
/// and mu adapted as in Levenberg-Marquardt: a step that lowers E is taken and mu shrinks, one
/// that does not is refused and mu grows. Why E in the damping: far from the target (or for an
/// unreachable one) E is large and the step is short and safe; near the solution E -> 0 and the
/// step becomes Gauss-Newton and converges quadratically (the last iterations square the error).
///
/// Joint limits: q stays in [lower + margin, upper - margin] (margin = the controller's
/// joint_limit_margin). A joint whose step would cross its bound is moved to the bound and held,
/// and the task is re-solved with the others (saturation in the null space, as in control_law);
/// at most 7 rounds per iteration. The step is then scaled (direction kept) to at most
/// max_step_rad per joint, which keeps it inside the bounds because they are convex.
///
/// Everything here is RT-safe: noexcept, fixed-size Eigen types, no allocation, bounded work.

#include <array>
#include <cstdint>

#include "kinematics/arm.hpp"
#include "kinematics/arm_data.hpp"
#include "kinematics/controller_params.hpp"

namespace kinematics {

struct IkOptions {
  double position_tolerance_m = 1e-6;       ///< converged when |p_d - p| is below this [m]
  double orientation_tolerance_rad = 1e-5;  ///< ... and the rotation angle to the target too [rad]
  /// Per seed; each iteration is one Jacobian (with FK). Converging runs from random seeds need
  /// 12 (median) to 34 (99th percentile); 40 loses none of the multi-seed successes 64 had.
  int max_iterations = 40;
  /// Metres per radian in the error norm. 0.5 m is about the reach of the wrist: a rotation
  /// costs what the same angle would move the hand.
  double orientation_weight_m = 0.5;
  double initial_damping = 1e-3;  ///< mu at the start of each seed
  double min_damping = 1e-9;      ///< mu never shrinks below this (J J^T + mu I stays invertible)
  double max_damping = 1e3;       ///< a seed whose mu grows past this is stuck: it stops
  double max_step_rad = 0.6;      ///< largest joint change per iteration [rad]
  /// A seed stops early when its error E has not fallen below (1 - stall_ratio) of its best
  /// within stall_iterations iterations: a local minimum (often against a limit).
  int stall_iterations = 8;
  double stall_ratio = 0.05;
  /// solve_ik_multi: how many pseudo-random seeds follow the structured ones, 0..kIkRandomSeeds.
  /// A single seed from a random posture converges about 55 % of the time (the rest end in a
  /// local minimum against a limit), and the hard targets fail from most seeds: measured on 2000
  /// random targets per arm, 4 random seeds solved 99.3 %, 8 solved 99.6-99.9 %.
  int random_seeds = 8;
  std::uint64_t random_state = 0x9e3779b97f4a7c15ULL;  ///< fixed, so the seeds are reproducible
  /// solve_ik_multi: stop after the first converged seed whose margin is at least this (1 never
  /// stops early; every seed is then tried and the best margin kept).
  double sufficient_margin = 1.0;
};

struct IkResult {
  JointVector q = JointVector::Zero();  ///< the solution, or the best posture found when not converged
  bool converged = false;               ///< both errors within IkOptions' tolerances
  double position_error_m = 0.0;        ///< |p_d - p(q)|
  double orientation_error_rad = 0.0;   ///< rotation angle from the tool at q to the target, [0, pi]
  int iterations = 0;                   ///< Jacobian evaluations spent (all seeds for the multi-seed forms)
  /// min_i min(q_i - lower_i, upper_i - q_i) / ((upper_i - lower_i) / 2): 1 with every joint at
  /// mid-range, 0 with one at a limit (the hard limit, not the margin).
  double min_limit_margin = 0.0;
  int seed_index = -1;  ///< which seed of solve_ik_multi gave q (0 for solve_ik; -1 if none ran)
};

/// Structured seeds (current, wrist flip, elbow variants and their combinations, mid-range) plus
/// the pseudo-random ones: the capacity of solve_ik_multi's fixed-size seed array.
inline constexpr int kIkStructuredSeeds = 7;
inline constexpr int kIkRandomSeeds = 8;
inline constexpr int kIkMaxSeeds = kIkStructuredSeeds + kIkRandomSeeds;

/// The minimum normalized margin of IkResult::min_limit_margin for q. RT-safe.
double limit_margin(const Arm& arm, const JointVector& q) noexcept;

/// Damped Newton from `seed` (clamped into the bounds first) to `target` (base -> desired
/// `frame` pose). Worst case options.max_iterations iterations. RT-safe; uses data as scratch.
[[nodiscard]] IkResult solve_ik(const Arm& arm, ArmData& data, const ControllerParams& params,
                                const Pose& target, ToolFrame frame, const JointVector& seed,
                                const IkOptions& options = {}) noexcept;

/// The seeds solve_ik_multi tries, in order, from the current joints q (each inside the bounds):
///   0 q;  1 the wrist flip of q (w0 -+ pi, -w1, w2 -+ pi, wrapped into the limits);
///   2, 3 q with e0 (upper-arm roll) +- 1 rad: the elbow elsewhere on its circle;
///   4, 5 the wrist flip of 2 and 3;  6 mid-range;  then options.random_seeds uniform draws.
/// Returns how many were written (kIkStructuredSeeds + clamped random_seeds). RT-safe.
int ik_seeds(const Arm& arm, const ControllerParams& params, const JointVector& q, const IkOptions& options,
             std::array<JointVector, kIkMaxSeeds>& seeds) noexcept;

/// Runs solve_ik from every seed of ik_seeds(q) and returns the converged solution with the
/// largest min_limit_margin, or, when none converges, the one with the smallest error.
/// Worst case (kIkStructuredSeeds + random_seeds) * max_iterations iterations: 15 * 40 = 600
/// Jacobians with the defaults, each with one 6x6 Cholesky solve per saturation round (at most
/// 8). RT-safe; uses data as scratch.
[[nodiscard]] IkResult solve_ik_multi(const Arm& arm, ArmData& data, const ControllerParams& params,
                                      const Pose& target, ToolFrame frame, const JointVector& q,
                                      const IkOptions& options = {}) noexcept;

namespace detail {
/// One Newton run's state, shared by solve_ik and IkSearch; not meant for callers.
struct IkRun {
  JointVector q, lo, hi;  // current iterate and the bounds with the margin
  Twist e;                // weighted error at q
  Jacobian j;             // weighted Jacobian at q
  double energy = 0.0;    // E = |e|^2 / 2 at q
  double best_energy = 0.0;
  double mu = 0.0;
  double position_sq = 0.0, half_sin = 0.0, half_cos = 1.0;  // |e_p|^2, sin and cos of half the angle
  int iterations = 0;
  int since_best = 0;  // iterations since E last fell by stall_ratio
  bool finished = false;
  bool converged = false;
};
}  // namespace detail

/// solve_ik_multi spread over control ticks: start() sets up the seeds, each step(n) runs at most
/// n iterations, and result() is the best so far (final once done()). After the last seed, or
/// at the first one good enough for options.sufficient_margin, done() is true and step() does
/// nothing. Stepping it to completion gives exactly solve_ik_multi's result. Holds its own
/// ArmData; the Arm and ControllerParams must outlive it. RT-safe (no allocation anywhere).
class IkSearch {
 public:
  IkSearch(const Arm& arm, const ControllerParams& params) noexcept : arm_(&arm), params_(&params) {}

  /// Begins a search for `target` from the current joints q; discards any search under way.
  void start(const Pose& target, ToolFrame frame, const JointVector& q,
             const IkOptions& options = {}) noexcept;
  /// Runs at most max(1, max_iterations) iterations; returns done(). Each iteration costs about
  /// 0.6 us here, so step(100) fits a 20 ms tick easily and the default search ends within 6.
  bool step(int max_iterations) noexcept;
  bool done() const noexcept { return done_; }
  /// The best posture so far (converged ones first, then margin; otherwise the smallest error).
  const IkResult& result() const noexcept { return best_; }
  /// Seeds finished so far, and the number of seeds of this search.
  int seeds_done() const noexcept { return seed_; }
  int seed_count() const noexcept { return seed_count_; }

  /// As step(), with the caller's workspace as scratch instead of the search's own.
  bool step(int max_iterations, ArmData& scratch) noexcept;

 private:
  const Arm* arm_;
  const ControllerParams* params_;
  ArmData data_;
  IkOptions options_;
  Pose target_ = Pose::Identity();
  ToolFrame frame_ = ToolFrame::kGripper;
  std::array<JointVector, kIkMaxSeeds> seeds_;
  int seed_count_ = 0;
  int seed_ = 0;  // the seed being run
  bool run_started_ = false;
  bool done_ = true;
  detail::IkRun run_;
  IkResult best_;
  double best_energy_ = 0.0;
  int total_iterations_ = 0;
};

}  // namespace kinematics
