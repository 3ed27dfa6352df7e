#pragma once
// A periodic thread's callback that only counts its cycles (tests of rt's set-up and threads).

#include <atomic>

#include "rt/cycle_info.hpp"

namespace rt_test {

struct CountCycles {
  std::atomic<int> cycles{0};
  rt::CycleAction on_cycle(const rt::CycleInfo&) noexcept {
    cycles.fetch_add(1);
    return rt::CycleAction::kContinue;
  }
};

}  // namespace rt_test
