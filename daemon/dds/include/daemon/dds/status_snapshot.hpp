#pragma once
/// What the control core reports every tick, as a plain struct: it crosses from the control
/// thread to the DDS thread through a wait-free latest-value box and never allocates to copy.
/// Frames: base (x forward, y left, z up). SI units.

#include <array>
#include <cstdint>

#include <Eigen/Geometry>

#include "daemon/dds/fixed_string.hpp"
#include "daemon/dds/operator_command.hpp"

namespace valved {

enum class ActiveArm : std::uint8_t { kNone, kLeft, kRight };

/// A valve pose estimate (sec. 3.2) in the base frame.
struct ValveEstimateSnapshot {
  bool valid = false;
  double age_s = 0.0;  ///< since the images it came from
  Eigen::Vector3d p_base = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_base = Eigen::Quaterniond::Identity();  ///< wheel orientation
  double alpha_rad = 0.0;                                      ///< angles of sec. 3.2
  double beta_rad = 0.0;
  double phi_rad = 0.0;
};

/// One arm's joints [rad], [rad/s]: measured positions and velocities, commanded velocities.
struct ArmJointsSnapshot {
  std::array<double, 7> position_rad{};
  std::array<double, 7> velocity_rad_s{};
  std::array<double, 7> command_rad_s{};
};

/// Control-thread timing from its fixed-size histograms [us].
struct TimingSnapshot {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
  std::uint64_t missed_periods = 0;
  double wake_p50_us = 0.0, wake_p99_us = 0.0, wake_max_us = 0.0;
  double compute_p50_us = 0.0, compute_p99_us = 0.0, compute_max_us = 0.0;
};

/// One camera's results as the control core took them: capture stamp -> first use [ms].
struct VisionLatencySnapshot {
  std::uint64_t results = 0;
  double p50_ms = 0.0, p99_ms = 0.0;
  std::uint64_t rejected = 0;  ///< frames the camera refused (CameraBackend::rejected)
};

/// What the real-time set-up obtained (priority, affinity, memory locking) and what it was refused.
struct RtSetupSnapshot {
  bool ok = false;
  bool enforced = false;
  bool memory_locked = false;
  int priority = 0;  ///< SCHED_FIFO priority obtained, 0: none
  int cpu = -1;      ///< pinned CPU, -1: none
  ReasonString message;
};

constexpr std::size_t kMaxFaults = 16;  ///< idl kMaxFaults

struct StatusSnapshot {
  std::int64_t stamp_ns = 0;  ///< CLOCK_REALTIME when taken
  bool simulator = false;     ///< the backend is the simulator (light/darken allowed)
  NameString state;
  StatePhaseString state_phase;  ///< "return/joint_way_back": the state and its sub-phase, or the state
  NameString previous_state;
  ReasonString reason;  ///< of the last transition
  double state_elapsed_s = 0.0;
  bool has_target = false;
  ValveTarget target;
  std::uint8_t pending_count = 0;
  std::array<ValveTarget, kMaxValveTargets> pending{};  ///< queued after target, in priority order
  ActiveArm active_arm = ActiveArm::kNone;
  double head_pan_rad = 0.0;
  ArmJointsSnapshot left;
  ArmJointsSnapshot right;
  ValveEstimateSnapshot latest;    ///< newest single estimate
  ValveEstimateSnapshot filtered;  ///< the filtered one the arm uses
  double e_p_m = 0.0;              ///< eq. (11) position error
  double e_o_rad = 0.0;            ///< eq. (11) orientation error
  TimingSnapshot timing;
  std::array<VisionLatencySnapshot, 3> vision{};  ///< head, left hand, right hand camera
  RtSetupSnapshot rt;
  std::uint8_t fault_count = 0;
  std::array<NameString, kMaxFaults> faults{};  ///< active faults as names
};

std::string_view to_string(ActiveArm arm) noexcept;

}  // namespace valved
