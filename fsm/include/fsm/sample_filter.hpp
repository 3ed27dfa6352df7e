#pragma once
/// The digital filter of sec. 4 over the valve samples of step 4, in the base frame: drop samples
/// whose pitch or yaw exceeds the gate (1.3 rad), take the mean, drop samples beyond k standard
/// deviations of it in any channel, take the mean again. Fixed capacity, RT-safe.

#include <array>

#include "fsm/inputs.hpp"
#include "fsm/outputs.hpp"

namespace fsm {

class SampleFilter {
 public:
  static constexpr int kCapacity = 256;

  void clear() noexcept { size_ = 0; }
  /// Adds a sample; false when full.
  bool add(const HandView& v) noexcept;
  int size() const noexcept { return size_; }

  /// The filtered estimate; invalid when fewer than `min_kept` samples survive.
  ValveEstimate result(double gate_rad, double sigmas, int min_kept, int spoke_count) const noexcept;

 private:
  std::array<HandView, kCapacity> samples_{};
  int size_ = 0;
};

}  // namespace fsm
