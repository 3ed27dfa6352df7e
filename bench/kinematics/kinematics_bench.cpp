// Our FK, Jacobian and full control step (eq. (15) with limits) against KDL on the same chain.
// Two baselines:
// - kdl_wdls_step: ChainFkSolverPos_recursive + ChainJntToJacSolver + ChainIkSolverVel_wdls, the
//   latter given the same lambda = |e|/w(q) and the same K e. Not the same law (WDLS damps only
//   near a singularity, no null-space term, no limits) and its Jacobian is computed twice (once
//   for w(q), once inside the solver): kinematics.step_speedup_vs_kdl flatters us.
// - kdl_eigen_step: KDL FK + the KDL Jacobian computed once, then our law written in Eigen
//   (eqs. (7), (8), (11)-(15), the position-limit rounds and the velocity scaling of
//   control_law.cpp): the same law, the same work (ours also fills its log fields: the rotation
//   angle, convergence). Its qdot is checked against ours to 1e-9 on the fixture's postures and on
//   postures near the limits (which exercise the rounds); the bench exits non-zero if they differ.
// Figures: kinematics.step_ns, .kdl_wdls_step_ns, .kdl_eigen_step_ns, .step_speedup_vs_kdl
// (kdl_wdls / ours), .step_speedup_vs_kdl_eigen (kdl_eigen / ours), .kdl_eigen_max_qdot_diff
// [rad/s], .step_allocations and .kdl_*_step_allocations (heap allocations per step, counted).

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolvervel_wdls.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "alloc_counter.hpp"
#include "bench_report.hpp"
#include "daemon/config/robot_loader.hpp"
#include "kdl_chain.hpp"
#include "kinematics/control_law.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/jacobian.hpp"

namespace {

using kinematics::JointVector;
using kinematics::ToolFrame;

struct Fixture {
  kinematics::RobotDescription robot =
      valved::load_robot_description(VALVED_SOURCE_DIR "/etc/robot/baxter.yaml");
  kinematics::Arm arm{robot.arm(kinematics::Side::kLeft)};
  KDL::Chain chain = kinematics_test::kdl_chain(robot.arm(kinematics::Side::kLeft), ToolFrame::kGripper);
  kinematics::ControllerParams params;
  std::vector<JointVector> qs;
  kinematics::Pose target;
  Fixture() {
    std::mt19937_64 rng(7);
    for (int n = 0; n < 64; ++n) {
      JointVector q;
      for (int i = 0; i < 7; ++i) {
        std::uniform_real_distribution<double> u(arm.lower()[i] * 0.8, arm.upper()[i] * 0.8);
        q[i] = u(rng);
      }
      qs.push_back(q);
    }
    kinematics::ArmData d;
    target = kinematics::forward(arm, d, qs[0], ToolFrame::kGripper);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_OursFk(benchmark::State& state) {
  Fixture& f = fixture();
  kinematics::ArmData d;
  std::size_t k = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(kinematics::forward(f.arm, d, f.qs[k++ & 63], ToolFrame::kGripper));
}
void BM_OursJacobian(benchmark::State& state) {
  Fixture& f = fixture();
  kinematics::ArmData d;
  std::size_t k = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(kinematics::jacobian(f.arm, d, f.qs[k++ & 63], ToolFrame::kGripper));
}
void BM_OursStep(benchmark::State& state) {
  Fixture& f = fixture();
  kinematics::ArmData d;
  std::size_t k = 0;
  for (auto _ : state) {
    const auto s =
        kinematics::control_step(f.arm, d, f.params, f.qs[k++ & 63], f.target, ToolFrame::kGripper);
    benchmark::DoNotOptimize(s.qdot);
  }
}

struct KdlStep {
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac;
  KDL::ChainIkSolverVel_wdls wdls;
  KDL::JntArray q{7}, qdot{7};
  KDL::Frame frame, target;
  KDL::Jacobian j{7};
  explicit KdlStep(const KDL::Chain& c) : fk(c), jac(c), wdls(c) {}

  // The paper's step with KDL: FK, Jacobian for w(q), lambda = |e|/w, then the WDLS solve of K e.
  void run(const JointVector& qv, const kinematics::ControllerParams& p) {
    for (int i = 0; i < 7; ++i) q(i) = qv[i];
    fk.JntToCart(q, frame);
    jac.JntToJac(q, j);
    const KDL::Twist e = KDL::diff(frame, target);
    const Eigen::Matrix<double, 6, 6> jjt = j.data * j.data.transpose();
    const double w = std::sqrt(std::max(0.0, jjt.determinant()));
    double en = 0.0;
    for (int i = 0; i < 6; ++i) en += e[i] * e[i];
    wdls.setLambda(kinematics::damping_factor(std::sqrt(en), w, p));
    KDL::Twist v;
    v.vel = e.vel * p.kp;
    v.rot = e.rot * p.ko;
    wdls.CartToJnt(q, v, qdot);
  }
};

// The same law as kinematics::control_step, on KDL's FK and Jacobian (each computed once) and
// written here in Eigen from control_law.hpp, independently of our code, so that equal qdot
// means equal work. Limits and the model's joint data come from the Arm (plain numbers).
struct KdlEigenStep {
  using Matrix6d = Eigen::Matrix<double, 6, 6>;
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac;
  KDL::JntArray q{7};
  KDL::Frame frame;
  KDL::Jacobian j_kdl{7};
  kinematics::Pose target = kinematics::Pose::Identity();
  JointVector lower, upper, middle, caps, qdot = JointVector::Zero();

  KdlEigenStep(const KDL::Chain& c, const kinematics::Arm& arm, const kinematics::ControllerParams& p)
      : fk(c),
        jac(c),
        lower(arm.lower()),
        upper(arm.upper()),
        middle(arm.middle()),
        caps(arm.velocity_limit().cwiseMin(JointVector::Constant(p.joint_speed_limit))) {}

  // eq. (12)'s lambda, clamped as control_law.hpp says.
  static double damping(double error_norm, double w, const kinematics::ControllerParams& p) {
    if (!(w > 0.0)) return p.damping_max;
    const double lambda = error_norm / w;
    if (!(lambda == lambda)) return p.damping_max;
    return std::clamp(lambda, p.damping_min, p.damping_max);
  }
  // w(q) = sqrt(det(J J^T)) from the Cholesky factor: det = prod(diag(L))^2.
  static double manipulability(const Eigen::LLT<Matrix6d>& llt) {
    return llt.info() == Eigen::Success ? llt.matrixLLT().diagonal().prod() : 0.0;
  }

  void run(const JointVector& qv, const kinematics::ControllerParams& p) {
    for (int i = 0; i < 7; ++i) q(i) = qv[i];
    fk.JntToCart(q, frame);
    jac.JntToJac(q, j_kdl);
    const kinematics::Jacobian j = j_kdl.data;

    // eqs. (7), (8): e_p, and e_o = Q_s Q_vd - Q_sd Q_v - S(Q_vd) Q_v with Q_d in Q's hemisphere.
    Eigen::Matrix3d r_now;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) r_now(a, b) = frame.M(a, b);
    const Eigen::Vector3d e_p = target.translation() - Eigen::Vector3d(frame.p.x(), frame.p.y(), frame.p.z());
    const Eigen::Quaterniond q_now(r_now);
    Eigen::Quaterniond q_des(target.linear());
    q_des.normalize();
    const double sign = q_now.dot(q_des) < 0.0 ? -1.0 : 1.0;
    const Eigen::Vector3d v_d = sign * q_des.vec();
    const Eigen::Vector3d e_o = q_now.w() * v_d - sign * q_des.w() * q_now.vec() - v_d.cross(q_now.vec());
    kinematics::Twist e;
    e << e_p, e_o;

    // eq. (11): K e (the fixture's params have no speed floors; max_qdot_difference checks).
    kinematics::Twist v;
    v << p.kp * e_p, p.ko * e_o;
    // eq. (13) as a gradient, times kj.
    const JointVector range = upper - lower;
    const JointVector mu = p.kj * (-(qv - middle).cwiseQuotient(range.cwiseProduct(range)) /
                                   static_cast<double>(kinematics::kArmJoints));

    // eq. (12): J* = J^T (J J^T + lambda^2 I)^-1, lambda = |e| / w(q).
    Matrix6d jjt;
    jjt.noalias() = j * j.transpose();
    Eigen::LLT<Matrix6d> llt(jjt);
    const double error_norm = e.norm();
    const double lambda = damping(error_norm, manipulability(llt), p);
    Matrix6d a = jjt;
    a.diagonal().array() += lambda * lambda;
    llt.compute(a);
    // eqs. (14), (15): u = J* K e, u_opt = (I - J# J) mu with J# damped by damping_min.
    JointVector u, u_opt = mu;
    u.noalias() = j.transpose() * llt.solve(v);
    kinematics::Twist j_mu;
    j_mu.noalias() = j * mu;
    if (lambda == p.damping_min) {  // the same matrix, already factored
      u_opt.noalias() -= j.transpose() * llt.solve(j_mu);
    } else {
      a = jjt;
      a.diagonal().array() += p.damping_min * p.damping_min;
      const Eigen::LLT<Matrix6d> llt_null(a);
      u_opt.noalias() -= j.transpose() * llt_null.solve(j_mu);
    }
    JointVector out = u + u_opt;

    // Position limits over one period: hold a joint that would cross one and re-solve the rest.
    const double dt = p.period_s > 0.0 ? p.period_s : 1e-3;
    JointVector lo, hi;
    for (int i = 0; i < kinematics::kArmJoints; ++i) {
      hi[i] = std::max(0.0, (upper[i] - p.joint_limit_margin - qv[i]) / dt);
      lo[i] = std::min(0.0, (lower[i] + p.joint_limit_margin - qv[i]) / dt);
    }
    JointVector q_held = JointVector::Zero();
    std::array<bool, kinematics::kArmJoints> held{};
    for (int round = 0; round < kinematics::kArmJoints; ++round) {
      bool changed = false;
      for (int i = 0; i < kinematics::kArmJoints; ++i) {
        if (!held[i] && (out[i] > hi[i] || out[i] < lo[i])) {
          q_held[i] = std::clamp(out[i], lo[i], hi[i]);
          held[i] = true;
          changed = true;
        }
      }
      if (!changed) break;
      kinematics::Jacobian j_free = j;
      JointVector mu_free = mu;
      for (int i = 0; i < kinematics::kArmJoints; ++i) {
        if (held[i]) {
          j_free.col(i).setZero();
          mu_free[i] = 0.0;
        }
      }
      kinematics::Twist v_free = v;
      v_free.noalias() -= j * q_held;
      Matrix6d a_free;
      a_free.noalias() = j_free * j_free.transpose();
      llt.compute(a_free);
      const double lambda_free = damping(error_norm, manipulability(llt), p);
      a = a_free;
      a.diagonal().array() += lambda_free * lambda_free;
      llt.compute(a);
      a_free.diagonal().array() += p.damping_min * p.damping_min;
      const Eigen::LLT<Matrix6d> llt_free_null(a_free);
      j_mu.noalias() = j_free * mu_free;
      out = q_held + mu_free;
      out.noalias() += j_free.transpose() * llt.solve(v_free);
      out.noalias() -= j_free.transpose() * llt_free_null.solve(j_mu);
    }

    // Velocity limits, direction kept.
    double scale = 1.0;
    for (int i = 0; i < kinematics::kArmJoints; ++i) {
      if (std::abs(out[i]) > caps[i]) scale = std::min(scale, caps[i] / std::abs(out[i]));
    }
    qdot = out * scale;
    if (!qdot.allFinite()) qdot.setZero();
  }
};

void BM_KdlFk(benchmark::State& state) {
  Fixture& f = fixture();
  KDL::ChainFkSolverPos_recursive fk(f.chain);
  KDL::JntArray q(7);
  KDL::Frame out;
  std::size_t k = 0;
  for (auto _ : state) {
    const JointVector& qv = f.qs[k++ & 63];
    for (int i = 0; i < 7; ++i) q(i) = qv[i];
    benchmark::DoNotOptimize(fk.JntToCart(q, out));
  }
}
void BM_KdlJacobian(benchmark::State& state) {
  Fixture& f = fixture();
  KDL::ChainJntToJacSolver jac(f.chain);
  KDL::JntArray q(7);
  KDL::Jacobian j(7);
  std::size_t k = 0;
  for (auto _ : state) {
    const JointVector& qv = f.qs[k++ & 63];
    for (int i = 0; i < 7; ++i) q(i) = qv[i];
    benchmark::DoNotOptimize(jac.JntToJac(q, j));
  }
}
void BM_KdlWdlsStep(benchmark::State& state) {
  Fixture& f = fixture();
  KdlStep s(f.chain);
  s.fk.JntToCart(KDL::JntArray(7), s.target);
  std::size_t k = 0;
  for (auto _ : state) {
    s.run(f.qs[k++ & 63], f.params);
    benchmark::DoNotOptimize(s.qdot.data);
  }
}

void BM_KdlEigenStep(benchmark::State& state) {
  Fixture& f = fixture();
  KdlEigenStep s(f.chain, f.arm, f.params);
  s.target = f.target;
  std::size_t k = 0;
  for (auto _ : state) {
    s.run(f.qs[k++ & 63], f.params);
    benchmark::DoNotOptimize(s.qdot);
  }
}

// Keeps every repetition's time per iteration [ns] by benchmark name; median() of them.
class Capture : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, std::vector<double>> ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Iteration) ns[r.run_name.function_name].push_back(r.GetAdjustedRealTime());
    }
    ConsoleReporter::ReportRuns(runs);
  }
  double median(const std::string& name) const {
    const auto it = ns.find(name);
    return it == ns.end() ? -1.0 : bench::percentile(it->second, 0.5);
  }
  double worst(const std::string& name) const {
    const auto it = ns.find(name);
    return it == ns.end() ? -1.0 : *std::max_element(it->second.begin(), it->second.end());
  }
};

constexpr int kAgreementPostures = 64 + 256;
constexpr double kAgreementTolerance = 1e-9;  // [rad/s]

// Largest |qdot_ours - qdot_baseline| over the fixture's postures and 256 more within 0.05 rad of
// a limit (there the position rounds hold joints); counts the steps ours held a joint in.
double max_qdot_difference(Fixture& f, int& held_steps) {
  std::vector<JointVector> qs = f.qs;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int n = 0; n < 256; ++n) {
    JointVector q;
    for (int i = 0; i < 7; ++i) q[i] = f.arm.lower()[i] + u(rng) * (f.arm.upper()[i] - f.arm.lower()[i]);
    const int i = n % 7;
    q[i] = n % 2 ? f.arm.upper()[i] - 0.05 * u(rng) : f.arm.lower()[i] + 0.05 * u(rng);
    qs.push_back(q);
  }
  KdlEigenStep baseline(f.chain, f.arm, f.params);
  baseline.target = f.target;
  kinematics::ArmData d;
  double worst = 0.0;
  held_steps = 0;
  for (const JointVector& q : qs) {
    const kinematics::ControlStep s =
        kinematics::control_step(f.arm, d, f.params, q, f.target, ToolFrame::kGripper);
    baseline.run(q, f.params);
    worst = std::max(worst, (s.qdot - baseline.qdot).cwiseAbs().maxCoeff());
    held_steps += s.held_joints != 0;
  }
  // The baseline leaves out the speed floors: the fixture's params must not use them.
  if (f.params.min_speed_m_s > 0.0 || f.params.min_angular_speed_rad_s > 0.0) return 1e300;
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Options options = bench::parse_options(argc, argv);
  std::vector<char*> args(argv, argv + argc);
  std::string min_time = std::string("--benchmark_min_time=") + (options.quick ? "0.05" : "0.5");
  args.push_back(min_time.data());
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  for (auto* b : {benchmark::RegisterBenchmark("ours/fk", BM_OursFk),
                  benchmark::RegisterBenchmark("ours/jacobian", BM_OursJacobian),
                  benchmark::RegisterBenchmark("ours/step", BM_OursStep),
                  benchmark::RegisterBenchmark("kdl/fk", BM_KdlFk),
                  benchmark::RegisterBenchmark("kdl/jacobian", BM_KdlJacobian),
                  benchmark::RegisterBenchmark("kdl/wdls_step", BM_KdlWdlsStep),
                  benchmark::RegisterBenchmark("kdl/eigen_step", BM_KdlEigenStep)}) {
    b->Unit(benchmark::kNanosecond)->Repetitions(options.quick ? 1 : 5)->ReportAggregatesOnly(false);
  }
  Capture capture;
  benchmark::RunSpecifiedBenchmarks(&capture);

  // Allocations per step, counted by the linked counting operator new.
  Fixture& f = fixture();
  kinematics::ArmData d;
  constexpr int kSteps = 1000;
  double sink = 0.0;
  testing_support::AllocationScope ours;
  for (int k = 0; k < kSteps; ++k) {
    sink += kinematics::control_step(f.arm, d, f.params, f.qs[k & 63], f.target, ToolFrame::kGripper).qdot[0];
  }
  const double ours_alloc = static_cast<double>(ours.count()) / kSteps;
  KdlStep kdl(f.chain);
  testing_support::AllocationScope theirs;
  for (int k = 0; k < kSteps; ++k) kdl.run(f.qs[k & 63], f.params);
  const double kdl_alloc = static_cast<double>(theirs.count()) / kSteps;
  KdlEigenStep kdl_eigen(f.chain, f.arm, f.params);
  kdl_eigen.target = f.target;
  testing_support::AllocationScope theirs_eigen;
  for (int k = 0; k < kSteps; ++k) kdl_eigen.run(f.qs[k & 63], f.params);
  const double kdl_eigen_alloc = static_cast<double>(theirs_eigen.count()) / kSteps;
  benchmark::DoNotOptimize(sink);

  // The baseline is the same law only if it gives the same qdot.
  int held_steps = 0;
  const double qdot_diff = max_qdot_difference(f, held_steps);
  std::printf(
      "kdl_eigen_step vs ours: max |qdot difference| %.3g rad/s over %d postures (%d with a joint held)\n",
      qdot_diff, kAgreementPostures, held_steps);
  const bool same_law = qdot_diff < kAgreementTolerance && held_steps > 0;
  if (!same_law)
    std::fprintf(stderr, "kdl_eigen_step does not compute our law (or no posture held a joint)\n");

  bench::Report report;
  const auto get = [&](const std::string& name) { return capture.median(name); };
  report.set("kinematics.fk_ns", get("ours/fk"));
  report.set("kinematics.jacobian_ns", get("ours/jacobian"));
  report.set("kinematics.step_ns", get("ours/step"));
  report.set("kinematics.kdl_fk_ns", get("kdl/fk"));
  report.set("kinematics.kdl_jacobian_ns", get("kdl/jacobian"));
  report.set("kinematics.kdl_wdls_step_ns", get("kdl/wdls_step"));
  report.set("kinematics.step_speedup_vs_kdl", get("kdl/wdls_step") / get("ours/step"));
  report.set("kinematics.kdl_eigen_step_ns", get("kdl/eigen_step"));
  report.set("kinematics.step_speedup_vs_kdl_eigen", get("kdl/eigen_step") / get("ours/step"));
  report.set("kinematics.kdl_eigen_max_qdot_diff", qdot_diff);
  report.set("kinematics.kdl_eigen_step_allocations", kdl_eigen_alloc);
  report.set("kinematics.step_worst_repetition_ns", capture.worst("ours/step"));
  report.set("kinematics.step_allocations", ours_alloc);
  report.set("kinematics.kdl_wdls_step_allocations", kdl_alloc);
  return report.finish(options) && same_law ? 0 : 1;
}
