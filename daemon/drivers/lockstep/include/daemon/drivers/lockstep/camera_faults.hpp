#pragma once
/// valved::CameraFaults: what goes wrong between a camera and its vision thread, injected by the
/// lock-step runner into the frames it renders (valve-eval --fault, make faults). Every fault is
/// drawn from the trial's seed, so a faulty trial replays exactly.

#include <optional>
#include <string>
#include <vector>

namespace valved {

struct CameraFaults {
  double drop_rate = 0.0;        ///< each frame lost with this probability
  double burst_every_s = 20.0;   ///< the bursts below start this often (at 10 s, 30 s, ...)
  double drop_burst_s = 0.0;     ///< ... and for this long every camera's frames are lost
  double freeze_burst_s = 0.0;   ///< ... or for this long each camera repeats its last frame
  double delay_s = 0.0;          ///< every result reaches the core this much later
  double garbage_rate = 0.0;     ///< a frame of noise instead, with this probability
  double wrong_size_rate = 0.0;  ///< a frame of half the size instead, with this probability

  bool any() const noexcept {
    return drop_rate > 0.0 || drop_burst_s > 0.0 || freeze_burst_s > 0.0 || delay_s > 0.0 ||
           garbage_rate > 0.0 || wrong_size_rate > 0.0;
  }
  /// True inside a burst of `length_s` at simulated time t.
  bool in_burst(double t, double length_s) const noexcept;
};

/// The named faults of the fault matrix: "camera_drop_10pct", "camera_drop_burst_2s",
/// "camera_delay_200ms", "camera_frozen_2s", "camera_garbage_10pct", "camera_wrong_size_10pct".
std::optional<CameraFaults> camera_fault_named(const std::string& name);
/// Every name camera_fault_named knows, in the matrix's order.
std::vector<std::string> camera_fault_names();

}  // namespace valved
