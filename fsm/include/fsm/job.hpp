#pragma once
/// A job: one valve to turn, as the operator asked for it. Jobs run in priority order.

#include <array>
#include <cstdint>

#include "kinematics/direction.hpp"

namespace fsm {

/// The valve "PANEL/VALVE" as the operator names it; the robot finds it by its lit LEDs.
struct ValveId {
  std::uint8_t panel = 0;
  std::uint8_t valve = 0;
  bool operator==(const ValveId&) const = default;
};

struct Job {
  ValveId valve;
  kinematics::Direction direction =
      kinematics::Direction::kClockwise;  ///< as seen from the robot facing the wheel
  double angle_rad = 1.5707963267948966;  ///< how far to turn, > 0
  std::uint32_t id = 0;                   ///< assigned by the machine on acceptance
};

/// Fixed-capacity FIFO of pending jobs: no allocation.
class JobQueue {
 public:
  static constexpr int kCapacity = 32;

  bool push(const Job& j) noexcept {
    if (size_ == kCapacity) return false;
    jobs_[(head_ + size_) % kCapacity] = j;
    ++size_;
    return true;
  }
  bool empty() const noexcept { return size_ == 0; }
  int size() const noexcept { return size_; }
  const Job& front() const noexcept { return jobs_[head_]; }
  const Job& at(int i) const noexcept { return jobs_[(head_ + i) % kCapacity]; }
  void pop() noexcept {
    if (size_ == 0) return;
    head_ = (head_ + 1) % kCapacity;
    --size_;
  }
  void clear() noexcept { head_ = size_ = 0; }

 private:
  std::array<Job, kCapacity> jobs_{};
  int head_ = 0;
  int size_ = 0;
};

}  // namespace fsm
