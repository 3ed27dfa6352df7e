// Inverse kinematics against KDL's ChainIkSolverPos_LMA on the same targets (FK of random
// in-limit postures, both arms) from the same random seeds. Success means 1e-6 m / 1e-5 rad
// (checked with our FK for both; KDL's LMA does not know the joint limits, so its answers are
// also counted inside the limits separately; its eps is the tolerance, 1e-6 on the weighted
// error, with the same orientation weight as ours). Figures:
//   kinematics.ik_us, .kdl_lma_us            median time of one single-seed solve [us]
//   kinematics.ik_speedup_vs_kdl             kdl_lma_us / ik_us
//   kinematics.ik_multi_us, _p99_us, _max_us solve_ik_multi (15 seeds) [us]
//   kinematics.ik_multi_margin03_us          median with sufficient_margin = 0.3 (stops at a good one)
//   kinematics.ik_success, .ik_multi_success, .kdl_lma_success, .kdl_lma_success_in_limits
//   kinematics.ik_iteration_ns               time per iteration (one Jacobian) of solve_ik_multi
//   kinematics.ik_multi_iterations_max, .ik_multi_worst_case_iterations (the documented bound)
//   kinematics.ik_multi_worst_target_us      the target that took most iterations, best of 50
//                                            repetitions (its cost with the core to itself)
//   kinematics.ik_multi_allocations          heap allocations per solve_ik_multi (counted)
// The figures above give KDL 500 iterations against our 40 and take medians over failed solves
// too. At equal work, single seed against single seed from the same seed (solve_ik, not the
// 15-seed solve_ik_multi), both capped at kinematics.ik_equal_iter_cap = IkOptions::max_iterations
// iterations (ours: one FK + Jacobian each; KDL's: one FK each, plus a Jacobian and its SVD when
// the step is taken). Solved: 1e-6 m / 1e-5 rad, as above; KDL's answer may lie outside the
// joint limits, ours never does, so "both solved" counts KDL's out-of-limit answers in its favour.
//   kinematics.ik_ours_success_rate, .ik_kdl_success_rate      fraction of targets solved
//   kinematics.ik_kdl_success_in_limits_rate                   ... by KDL inside the joint limits
//   kinematics.ik_both_solved_rate                             fraction both solved
//   kinematics.ik_both_solved_median_us_ours, _kdl             median time to success on those [us]
//   kinematics.ik_speedup_vs_kdl_equal_work                    _kdl / _ours

#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

#include <kdl/chainiksolverpos_lma.hpp>

#include "alloc_counter.hpp"
#include "bench_report.hpp"
#include "daemon/config/robot_loader.hpp"
#include "kdl_chain.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/quaternion_error.hpp"

namespace {

using kinematics::JointVector;
using kinematics::Pose;
using kinematics::ToolFrame;
using Clock = std::chrono::steady_clock;

double us_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

JointVector uniform_joints(const kinematics::Arm& a, std::mt19937_64& rng, double inset) {
  JointVector q;
  for (int i = 0; i < kinematics::kArmJoints; ++i) {
    const double range = a.upper()[i] - a.lower()[i];
    std::uniform_real_distribution<double> u(a.lower()[i] + inset * range, a.upper()[i] - inset * range);
    q[i] = u(rng);
  }
  return q;
}

bool solved(const kinematics::Arm& a, kinematics::ArmData& d, const JointVector& q, const Pose& target) {
  const Pose& p = kinematics::forward(a, d, q, ToolFrame::kGripper);
  const double dp = (p.translation() - target.translation()).norm();
  const double dr =
      kinematics::rotation_angle(Eigen::Quaterniond(p.linear()), Eigen::Quaterniond(target.linear()));
  return dp < 1e-6 && dr < 1e-5;
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Options options = bench::parse_options(argc, argv);
  const kinematics::RobotDescription robot =
      valved::load_robot_description(VALVED_SOURCE_DIR "/etc/robot/baxter.yaml");
  const kinematics::ControllerParams params;
  const kinematics::IkOptions ik;
  const int per_arm = options.quick ? 200 : 1000;

  kinematics::IkOptions good_enough = ik;
  good_enough.sufficient_margin = 0.3;
  std::vector<double> t_ours, t_multi, t_kdl, t_quick, t_both_ours, t_both_kdl;
  double multi_iterations = 0.0, multi_time = 0.0;
  int ours_ok = 0, multi_ok = 0, quick_ok = 0, kdl_ok = 0, kdl_ok_in_limits = 0, worst_iterations = 0,
      total = 0;
  const int equal_cap = ik.max_iterations;
  int kdl_eq_ok = 0, kdl_eq_ok_in_limits = 0, both_ok = 0;
  std::uint64_t allocations = 0;
  struct Case {
    kinematics::Side side;
    Pose target;
    JointVector seed;
  } worst{kinematics::Side::kLeft, Pose::Identity(), JointVector::Zero()};
  for (const kinematics::Side side : {kinematics::Side::kLeft, kinematics::Side::kRight}) {
    const kinematics::Arm arm(robot.arm(side));
    const KDL::Chain chain = kinematics_test::kdl_chain(robot.arm(side), ToolFrame::kGripper);
    Eigen::Matrix<double, 6, 1> weights;
    weights << 1, 1, 1, ik.orientation_weight_m, ik.orientation_weight_m, ik.orientation_weight_m;
    KDL::ChainIkSolverPos_LMA lma(chain, weights, 1e-6, 500);
    KDL::ChainIkSolverPos_LMA lma_equal(chain, weights, 1e-6, equal_cap);
    kinematics::ArmData d;
    std::mt19937_64 rng(side == kinematics::Side::kLeft ? 17 : 18);
    KDL::JntArray q_init(7), q_out(7);
    for (int n = 0; n < per_arm; ++n, ++total) {
      const Pose target = kinematics::forward(arm, d, uniform_joints(arm, rng, 0.01), ToolFrame::kGripper);
      const JointVector seed = uniform_joints(arm, rng, 0.0);

      auto t0 = Clock::now();
      const kinematics::IkResult r =
          kinematics::solve_ik(arm, d, params, target, ToolFrame::kGripper, seed, ik);
      const double ours_us = us_since(t0);
      t_ours.push_back(ours_us);
      const bool ours_solved = r.converged && solved(arm, d, r.q, target);
      ours_ok += ours_solved;

      const testing_support::AllocationScope scope;
      t0 = Clock::now();
      const kinematics::IkResult m =
          kinematics::solve_ik_multi(arm, d, params, target, ToolFrame::kGripper, seed, ik);
      const double dt = us_since(t0);
      allocations += scope.count();
      t_multi.push_back(dt);
      multi_time += dt;
      multi_iterations += m.iterations;
      if (m.iterations > worst_iterations) {
        worst_iterations = m.iterations;
        worst = {side, target, seed};
      }
      multi_ok += m.converged && solved(arm, d, m.q, target);

      t0 = Clock::now();
      const kinematics::IkResult g =
          kinematics::solve_ik_multi(arm, d, params, target, ToolFrame::kGripper, seed, good_enough);
      t_quick.push_back(us_since(t0));
      quick_ok += g.converged;

      KDL::Frame goal;
      for (int i = 0; i < 3; ++i) {
        goal.p(i) = target.translation()[i];
        for (int k = 0; k < 3; ++k) goal.M(i, k) = target.linear()(i, k);
      }
      for (int i = 0; i < 7; ++i) q_init(i) = seed[i];
      t0 = Clock::now();
      lma.CartToJnt(q_init, goal, q_out);
      t_kdl.push_back(us_since(t0));
      JointVector qk;
      for (int i = 0; i < 7; ++i) qk[i] = q_out(i);
      if (solved(arm, d, qk, target)) {
        ++kdl_ok;
        kdl_ok_in_limits += arm.within_limits(qk);
      }

      // Equal work: KDL from the same seed with our iteration cap.
      t0 = Clock::now();
      lma_equal.CartToJnt(q_init, goal, q_out);
      const double kdl_us = us_since(t0);
      for (int i = 0; i < 7; ++i) qk[i] = q_out(i);
      const bool kdl_solved = solved(arm, d, qk, target);
      kdl_eq_ok += kdl_solved;
      kdl_eq_ok_in_limits += kdl_solved && arm.within_limits(qk);
      if (ours_solved && kdl_solved) {
        ++both_ok;
        t_both_ours.push_back(ours_us);
        t_both_kdl.push_back(kdl_us);
      }
    }
  }

  // Timing of the hardest case alone: the minimum over repetitions removes preemption by other
  // processes, which on a shared machine dominates the maximum above.
  double worst_target_us = 1e300;
  {
    const kinematics::Arm arm(robot.arm(worst.side));
    kinematics::ArmData d;
    for (int k = 0; k < 50; ++k) {
      const auto t0 = Clock::now();
      const kinematics::IkResult m =
          kinematics::solve_ik_multi(arm, d, params, worst.target, ToolFrame::kGripper, worst.seed, ik);
      worst_target_us = std::min(worst_target_us, us_since(t0));
      if (m.iterations != worst_iterations) return 1;  // deterministic: the same work each time
    }
  }

  bench::Report report;
  report.set("kinematics.ik_multi_worst_target_us", worst_target_us);
  const double n = static_cast<double>(total);
  report.set("kinematics.ik_us", bench::percentile(t_ours, 0.5));
  report.set("kinematics.kdl_lma_us", bench::percentile(t_kdl, 0.5));
  report.set("kinematics.ik_speedup_vs_kdl", bench::percentile(t_kdl, 0.5) / bench::percentile(t_ours, 0.5));
  report.set("kinematics.ik_multi_us", bench::percentile(t_multi, 0.5));
  report.set("kinematics.ik_multi_p99_us", bench::percentile(t_multi, 0.99));
  report.set("kinematics.ik_multi_max_us", bench::percentile(t_multi, 1.0));
  report.set("kinematics.ik_multi_margin03_us", bench::percentile(t_quick, 0.5));
  report.set("kinematics.ik_multi_margin03_success", quick_ok / n);
  report.set("kinematics.ik_success", ours_ok / n);
  report.set("kinematics.ik_multi_success", multi_ok / n);
  report.set("kinematics.kdl_lma_success", kdl_ok / n);
  report.set("kinematics.kdl_lma_success_in_limits", kdl_ok_in_limits / n);
  report.set("kinematics.ik_iteration_ns", 1e3 * multi_time / multi_iterations);
  report.set("kinematics.ik_multi_iterations_max", worst_iterations);
  report.set("kinematics.ik_multi_worst_case_iterations",
             (kinematics::kIkStructuredSeeds + ik.random_seeds) * ik.max_iterations);
  report.set("kinematics.ik_multi_allocations", static_cast<double>(allocations) / n);
  report.set("kinematics.ik_equal_iter_cap", equal_cap);
  report.set("kinematics.ik_ours_success_rate", ours_ok / n);
  report.set("kinematics.ik_kdl_success_rate", kdl_eq_ok / n);
  report.set("kinematics.ik_kdl_success_in_limits_rate", kdl_eq_ok_in_limits / n);
  report.set("kinematics.ik_both_solved_rate", both_ok / n);
  const double both_ours = bench::percentile(t_both_ours, 0.5), both_kdl = bench::percentile(t_both_kdl, 0.5);
  report.set("kinematics.ik_both_solved_median_us_ours", both_ours);
  report.set("kinematics.ik_both_solved_median_us_kdl", both_kdl);
  report.set("kinematics.ik_speedup_vs_kdl_equal_work", both_kdl / both_ours);
  return report.finish(options) ? 0 : 1;
}
