#pragma once
/// A stand-in for the control core in the latency bench: the arithmetic of one 20 ms cycle of the
/// paper's controller (a 6x7 Jacobian, the DLS solve of eq. (12), a joint-velocity update) and a
/// status record leaving through a LatestValue, a few microseconds in all. To measure the real
/// core, give run_phase() a CycleCallback bound to it instead.

#include <cmath>
#include <cstdint>

#include <Eigen/Dense>

#include "rt/cycle_info.hpp"
#include "rt/latest_value.hpp"

namespace bench_rt {

/// What the cycle publishes each period (read by nobody in the bench, but written as for real).
struct CycleStatus {
  std::uint64_t cycle = 0;
  double error_norm = 0.0;
  bool late = false;
};

/// One control-like cycle. RT-safe: fixed-size Eigen types only.
class ControlWorkload {
 public:
  using Vector7 = Eigen::Matrix<double, 7, 1>;
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  using Jacobian = Eigen::Matrix<double, 6, 7>;

  rt::CycleAction on_cycle(const rt::CycleInfo& info) noexcept {
    // A Jacobian that depends on q (so nothing is hoisted out of the loop), then
    // eq. (12): qdot = J^T (J J^T + lambda^2 I)^-1 e, one solve, as one cycle of the paper's controller does.
    constexpr int kSolvesPerCycle = 1;
    const double dt = info.late() ? 0.0 : 0.02;  // a late cycle holds the command
    for (int s = 0; s < kSolvesPerCycle; ++s) {
      for (int c = 0; c < 7; ++c) {
        for (int r = 0; r < 6; ++r) j_(r, c) = std::sin(q_(c) + 0.3 * r) * std::cos(0.7 * q_((c + r) % 7));
      }
      const Vector6 e = target_ - j_ * q_;
      const Eigen::Matrix<double, 6, 6> a =
          j_ * j_.transpose() + 0.01 * Eigen::Matrix<double, 6, 6>::Identity();
      const Vector7 qdot = j_.transpose() * a.ldlt().solve(e);
      q_ += dt * qdot.cwiseMax(-1.0).cwiseMin(1.0);
      error_ = e.norm();
    }
    status_.write(CycleStatus{info.cycle, error_, info.late()});
    return rt::CycleAction::kContinue;
  }

  double error() const noexcept { return error_; }  ///< last error norm (keeps the work observable)

 private:
  Vector7 q_ = Vector7::Constant(0.1);
  Vector6 target_ = (Vector6() << 0.6, 0.2, 0.3, 0.0, 0.1, 0.0).finished();
  Jacobian j_ = Jacobian::Zero();
  double error_ = 0.0;
  rt::LatestValue<CycleStatus> status_;
};

}  // namespace bench_rt
