// Our FK, Jacobian and full control step (eq. (15) with limits) against KDL on the same chain:
// ChainFkSolverPos_recursive + ChainJntToJacSolver + ChainIkSolverVel_wdls, the latter given the
// same lambda = |e|/w(q) and the same K e. Figures: kinematics.step_ns, .kdl_wdls_step_ns,
// .step_speedup_vs_kdl (KDL / ours), .step_allocations (heap allocations per step, counted).

#include <algorithm>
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
#include "daemon/robot_loader.hpp"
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
                  benchmark::RegisterBenchmark("kdl/wdls_step", BM_KdlWdlsStep)}) {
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
  benchmark::DoNotOptimize(sink);

  bench::Report report;
  const auto get = [&](const std::string& name) { return capture.median(name); };
  report.set("kinematics.fk_ns", get("ours/fk"));
  report.set("kinematics.jacobian_ns", get("ours/jacobian"));
  report.set("kinematics.step_ns", get("ours/step"));
  report.set("kinematics.kdl_fk_ns", get("kdl/fk"));
  report.set("kinematics.kdl_jacobian_ns", get("kdl/jacobian"));
  report.set("kinematics.kdl_wdls_step_ns", get("kdl/wdls_step"));
  report.set("kinematics.step_speedup_vs_kdl", get("kdl/wdls_step") / get("ours/step"));
  report.set("kinematics.step_worst_repetition_ns", capture.worst("ours/step"));
  report.set("kinematics.step_allocations", ours_alloc);
  report.set("kinematics.kdl_wdls_step_allocations", kdl_alloc);
  return report.finish(options) ? 0 : 1;
}
