#pragma once
/// vision::EstimateFilter: the digital filter of sec. 4 over one "Pose Estimation" step's
/// samples: drop estimates with |alpha| or |beta| above the gate (paper: 1.3 rad), take the
/// mean, drop those beyond k standard deviations (paper: 2) in any of position x, y, z, alpha,
/// beta, phi, take the mean again. phi is averaged on its pi/2 period (the LEDs' symmetry).
/// Fixed capacity, allocation-free, RT-safe.

#include <array>

#include <Eigen/Core>

#include "vision/valve_pose.hpp"

namespace vision {

struct FilteredEstimate {
  bool valid = false;
  int used = 0;                                            ///< samples in the final mean
  int gated = 0;                                           ///< dropped by the |alpha|, |beta| gate
  int outliers = 0;                                        ///< dropped beyond k sigma
  Eigen::Vector3d position_cam = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d normal_cam = -Eigen::Vector3d::UnitZ();  ///< mean eta, unit
  double distance_m = 0.0;
  double alpha_rad = 0.0;
  double beta_rad = 0.0;
  double phi_rad = 0.0;
  Eigen::Vector3d position_sigma = Eigen::Vector3d::Zero();  ///< spread of the kept samples [m]
};

class EstimateFilter {
 public:
  static constexpr int kCapacity = 128;

  /// gate_rad: |alpha|, |beta| limit; sigmas: outlier distance in standard deviations.
  EstimateFilter(double gate_rad = 1.3, double sigmas = 2.0) : gate_(gate_rad), sigmas_(sigmas) {}

  /// Adds a valid pose; false when it is invalid or the filter is full. RT-safe.
  bool add(const ValvePose& pose);
  void clear() { n_ = 0; }
  int size() const { return n_; }
  bool full() const { return n_ >= kCapacity; }

  /// The filtered estimate of the samples so far (valid needs at least one gated sample). RT-safe.
  FilteredEstimate result() const;

 private:
  struct Sample {
    Eigen::Vector3d p, n;
    double alpha, beta, phi;
  };
  std::array<Sample, kCapacity> s_{};
  int n_ = 0;
  double gate_, sigmas_;
};

}  // namespace vision
