#include "kinematics/inverse_kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "kinematics/jacobian.hpp"
#include "kinematics/quaternion_error.hpp"

namespace kinematics {

namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using detail::IkRun;

constexpr double kPi = 3.14159265358979323846;

// The target and tolerances once per solve, in the forms every iteration compares cheaply.
struct Goal {
  Eigen::Vector3d position;
  Eigen::Quaterniond rotation;
  ToolFrame frame;
  double position_tolerance_sq;  // tolerance^2 [m^2]
  double half_angle_tan;         // tan(tolerance / 2): angle < tol <=> sin(a/2) < cos(a/2) tan(tol/2)
};

Goal make_goal(const Pose& target, ToolFrame frame, const IkOptions& o) noexcept {
  Goal g{target.translation(), Eigen::Quaterniond(target.linear()), frame,
         o.position_tolerance_m * std::abs(o.position_tolerance_m),
         std::tan(0.5 * std::clamp(o.orientation_tolerance_rad, 0.0, 3.0))};
  g.rotation.normalize();
  return g;
}

// Bounds with the controller's margin; a margin wider than half a range collapses to mid-range
// rather than inverting the interval.
void bounds(const Arm& arm, const ControllerParams& p, JointVector& lo, JointVector& hi) noexcept {
  const double m = std::max(0.0, p.joint_limit_margin);
  for (int i = 0; i < kArmJoints; ++i) {
    lo[i] = std::min(arm.lower()[i] + m, arm.middle()[i]);
    hi[i] = std::max(arm.upper()[i] - m, arm.middle()[i]);
  }
}

// Weighted Jacobian, weighted error and E at q; also the unweighted errors for the tolerances.
struct Evaluation {
  Jacobian j;
  Twist e;
  double energy;
  double position_sq;  // |p_d - p|^2
  double half_sin;     // sin(angle / 2) = |e_o|
  double half_cos;     // cos(angle / 2) = |Q . Q_d|
};

void evaluate(const Arm& arm, ArmData& data, const Goal& goal, double weight, const JointVector& q,
              Evaluation& out) noexcept {
  out.j = jacobian(arm, data, q, goal.frame);
  out.j.bottomRows<3>() *= weight;
  const Eigen::Vector3d e_p = goal.position - data.tool.translation();
  const Eigen::Quaterniond now(data.tool.linear());
  // 2 e_o is the rotation vector for small angles (|e_o| = sin(angle/2)): Newton's model then
  // matches J_w to first order and converges quadratically.
  const Eigen::Vector3d e_o = quaternion_error(now, goal.rotation);
  out.e << e_p, (2.0 * weight) * e_o;
  out.energy = 0.5 * out.e.squaredNorm();
  // The angles themselves (atan2) only for the result: the tolerance test needs none.
  out.position_sq = e_p.squaredNorm();
  out.half_sin = e_o.norm();
  out.half_cos = std::abs(now.dot(goal.rotation));
  if (!std::isfinite(out.energy)) out.energy = std::numeric_limits<double>::infinity();
}

bool within_tolerance(const Evaluation& ev, const Goal& g) noexcept {
  return ev.position_sq < g.position_tolerance_sq && ev.half_sin < ev.half_cos * g.half_angle_tan;
}

void take(IkRun& r, const JointVector& q, const Evaluation& ev, const Goal& g) noexcept {
  r.q = q;
  r.j = ev.j;
  r.e = ev.e;
  r.energy = ev.energy;
  r.position_sq = ev.position_sq;
  r.half_sin = ev.half_sin;
  r.half_cos = ev.half_cos;
  r.converged = within_tolerance(ev, g);
  if (r.converged) r.finished = true;
}

// The LM step from r.q with damping delta, every joint kept in [lo, hi]: joints whose step would
// cross a bound are moved onto it and held, the task re-solved with the rest (at most n rounds).
JointVector limited_step(const IkRun& r, double delta) noexcept {
  const JointVector room_hi = r.hi - r.q;  // >= 0: q is always inside the bounds
  const JointVector room_lo = r.lo - r.q;  // <= 0
  JointVector dq_held = JointVector::Zero();
  JointVector dq;
  std::uint8_t held = 0;
  Jacobian j_free = r.j;
  Twist rhs = r.e;
  for (int round = 0; round <= kArmJoints; ++round) {
    Matrix6d a;
    a.noalias() = j_free * j_free.transpose();
    a.diagonal().array() += delta;
    const Eigen::LLT<Matrix6d> llt(a);
    dq = dq_held;
    dq.noalias() += j_free.transpose() * llt.solve(rhs);
    bool changed = false;
    for (int i = 0; i < kArmJoints; ++i) {
      if ((held >> i) & 1u) continue;
      if (dq[i] > room_hi[i] || dq[i] < room_lo[i]) {
        dq_held[i] = std::clamp(dq[i], room_lo[i], room_hi[i]);
        held = static_cast<std::uint8_t>(held | (1u << i));
        j_free.col(i).setZero();
        changed = true;
      }
    }
    if (!changed) break;
    rhs = r.e;
    rhs.noalias() -= r.j * dq_held;
  }
  // After the last round the free joints may still overshoot by rounding: clamp.
  dq = dq.cwiseMax(room_lo).cwiseMin(room_hi);
  return dq;
}

void begin_run(const Arm& arm, ArmData& data, const ControllerParams& params, const Goal& goal,
               const IkOptions& o, const JointVector& seed, IkRun& r) noexcept {
  bounds(arm, params, r.lo, r.hi);
  r.iterations = 1;
  r.since_best = 0;
  r.finished = false;
  r.converged = false;
  r.mu = o.initial_damping;
  JointVector q = seed;
  for (int i = 0; i < kArmJoints; ++i) q[i] = std::isfinite(q[i]) ? q[i] : arm.middle()[i];
  q = q.cwiseMax(r.lo).cwiseMin(r.hi);
  Evaluation ev;
  evaluate(arm, data, goal, o.orientation_weight_m, q, ev);
  take(r, q, ev, goal);
  r.best_energy = r.energy;
  if (!std::isfinite(r.energy) || r.iterations >= o.max_iterations) r.finished = true;
}

void iterate(const Arm& arm, ArmData& data, const Goal& goal, const IkOptions& o, IkRun& r) noexcept {
  if (r.finished) return;
  JointVector dq = limited_step(r, r.energy + r.mu);
  const double biggest = dq.cwiseAbs().maxCoeff();
  if (biggest > o.max_step_rad) dq *= o.max_step_rad / biggest;
  const JointVector q_trial = r.q + dq;
  Evaluation ev;
  evaluate(arm, data, goal, o.orientation_weight_m, q_trial, ev);
  ++r.iterations;
  if (ev.energy < r.energy) {
    take(r, q_trial, ev, goal);
    r.mu = std::max(o.min_damping, r.mu * 0.1);
  } else {
    // Refused: the model overshot. More damping shortens the next step towards the gradient.
    r.mu *= 10.0;
    if (r.mu > o.max_damping) r.finished = true;
  }
  if (r.energy < (1.0 - o.stall_ratio) * r.best_energy) {
    r.best_energy = r.energy;
    r.since_best = 0;
  } else if (++r.since_best >= o.stall_iterations) {
    r.finished = true;
  }
  if (r.iterations >= o.max_iterations) r.finished = true;
}

IkResult to_result(const Arm& arm, const IkRun& r) noexcept {
  IkResult out;
  out.q = r.q;
  out.converged = r.converged;
  out.position_error_m = std::sqrt(r.position_sq);
  out.orientation_error_rad = 2.0 * std::atan2(r.half_sin, r.half_cos);
  out.iterations = r.iterations;
  out.min_limit_margin = limit_margin(arm, r.q);
  out.seed_index = 0;
  return out;
}

// splitmix64 (Steele et al. 2014): a fixed, allocation-free stream for the random seeds.
std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double uniform01(std::uint64_t& state) noexcept {
  return static_cast<double>(splitmix64(state) >> 11) * (1.0 / 9007199254740992.0);
}

// The angle a +- pi that lies inside [lo, hi] (the other branch of a roll joint), or the nearer
// bound when neither does (|a| < pi - limit, a sliver of Baxter's +-3.059 rad).
double flip_angle(double a, double lo, double hi) noexcept {
  const double up = a + kPi;
  const double down = a - kPi;
  if (up <= hi) return up;
  if (down >= lo) return down;
  return std::clamp(a > 0.0 ? down : up, lo, hi);
}

// The other wrist branch: Rz(a) Ry(b) Rz(c) = Rz(a + pi) Ry(-b) Rz(c + pi). Baxter's 1 cm w1
// offset makes it approximate; Newton removes the rest.
JointVector wrist_flip(const JointVector& q, const JointVector& lo, const JointVector& hi) noexcept {
  JointVector f = q;
  f[4] = flip_angle(q[4], lo[4], hi[4]);
  f[5] = std::clamp(-q[5], lo[5], hi[5]);
  f[6] = flip_angle(q[6], lo[6], hi[6]);
  return f;
}

// Converged beats not converged; among converged the larger margin wins, otherwise lower E.
bool better(bool converged, double margin, double energy, const IkResult& best, double best_energy) noexcept {
  if (best.seed_index < 0) return true;
  if (converged != best.converged) return converged;
  if (converged) return margin > best.min_limit_margin;
  return energy < best_energy;
}

}  // namespace

double limit_margin(const Arm& arm, const JointVector& q) noexcept {
  double m = 1.0;
  for (int i = 0; i < kArmJoints; ++i) {
    const double half = 0.5 * (arm.upper()[i] - arm.lower()[i]);
    m = std::min(m, std::min(q[i] - arm.lower()[i], arm.upper()[i] - q[i]) / half);
  }
  return m;
}

IkResult solve_ik(const Arm& arm, ArmData& data, const ControllerParams& params, const Pose& target,
                  ToolFrame frame, const JointVector& seed, const IkOptions& options) noexcept {
  const Goal goal = make_goal(target, frame, options);
  IkRun r;
  begin_run(arm, data, params, goal, options, seed, r);
  while (!r.finished) iterate(arm, data, goal, options, r);
  return to_result(arm, r);
}

int ik_seeds(const Arm& arm, const ControllerParams& params, const JointVector& q, const IkOptions& options,
             std::array<JointVector, kIkMaxSeeds>& seeds) noexcept {
  JointVector lo, hi;
  bounds(arm, params, lo, hi);
  JointVector current = q;
  for (int i = 0; i < kArmJoints; ++i) current[i] = std::isfinite(q[i]) ? q[i] : arm.middle()[i];
  current = current.cwiseMax(lo).cwiseMin(hi);
  // e0 +- 1 rad rolls the upper arm: a start elsewhere on the 7-DoF self-motion (another elbow
  // position), which the local iteration, held by the limits, rarely reaches on its own.
  constexpr double kElbowSwing = 1.0;
  JointVector elbow_up = current;
  elbow_up[2] = std::clamp(current[2] + kElbowSwing, lo[2], hi[2]);
  JointVector elbow_down = current;
  elbow_down[2] = std::clamp(current[2] - kElbowSwing, lo[2], hi[2]);
  seeds[0] = current;
  seeds[1] = wrist_flip(current, lo, hi);
  seeds[2] = elbow_up;
  seeds[3] = elbow_down;
  seeds[4] = wrist_flip(elbow_up, lo, hi);
  seeds[5] = wrist_flip(elbow_down, lo, hi);
  seeds[6] = arm.middle().cwiseMax(lo).cwiseMin(hi);
  const int n_random = std::clamp(options.random_seeds, 0, kIkRandomSeeds);
  std::uint64_t state = options.random_state;
  for (int k = 0; k < n_random; ++k) {
    JointVector& s = seeds[kIkStructuredSeeds + k];
    for (int i = 0; i < kArmJoints; ++i) s[i] = lo[i] + uniform01(state) * (hi[i] - lo[i]);
  }
  return kIkStructuredSeeds + n_random;
}

IkResult solve_ik_multi(const Arm& arm, ArmData& data, const ControllerParams& params, const Pose& target,
                        ToolFrame frame, const JointVector& q, const IkOptions& options) noexcept {
  IkSearch search(arm, params);
  search.start(target, frame, q, options);
  // Each call runs at least one iteration until done, so this ends within the worst case.
  while (!search.step(1 << 20, data)) {
  }
  return search.result();
}

void IkSearch::start(const Pose& target, ToolFrame frame, const JointVector& q,
                     const IkOptions& options) noexcept {
  options_ = options;
  options_.max_iterations = std::max(1, options.max_iterations);
  target_ = target;
  frame_ = frame;
  seed_count_ = ik_seeds(*arm_, *params_, q, options_, seeds_);
  seed_ = 0;
  run_started_ = false;
  done_ = !target.matrix().allFinite();
  best_ = IkResult{};
  best_.q = seeds_[0];
  best_.position_error_m = best_.orientation_error_rad = std::nan("");
  best_.min_limit_margin = limit_margin(*arm_, seeds_[0]);
  best_energy_ = std::numeric_limits<double>::infinity();
  total_iterations_ = 0;
}

bool IkSearch::step(int max_iterations) noexcept {
  return step(max_iterations, data_);
}

bool IkSearch::step(int max_iterations, ArmData& scratch) noexcept {
  if (done_) return true;
  const Goal goal = make_goal(target_, frame_, options_);
  int budget = std::max(1, max_iterations);
  while (budget > 0 && !done_) {
    if (!run_started_) {
      begin_run(*arm_, scratch, *params_, goal, options_, seeds_[seed_], run_);
      run_started_ = true;
      budget -= 1;
      total_iterations_ += 1;
    } else {
      const int before = run_.iterations;
      iterate(*arm_, scratch, goal, options_, run_);
      budget -= run_.iterations - before;
      total_iterations_ += run_.iterations - before;
    }
    if (!run_.finished) continue;
    const double margin = limit_margin(*arm_, run_.q);
    if (better(run_.converged, margin, run_.energy, best_, best_energy_)) {
      best_ = to_result(*arm_, run_);
      best_.seed_index = seed_;
      best_energy_ = run_.energy;
    }
    run_started_ = false;
    ++seed_;
    if (seed_ >= seed_count_ || (run_.converged && margin >= options_.sufficient_margin)) done_ = true;
  }
  best_.iterations = total_iterations_;
  return done_;
}

}  // namespace kinematics
