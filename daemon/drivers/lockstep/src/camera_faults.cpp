#include "daemon/drivers/lockstep/camera_faults.hpp"

#include <cmath>

namespace valved {

bool CameraFaults::in_burst(double t, double length_s) const noexcept {
  if (length_s <= 0.0 || burst_every_s <= 0.0) return false;
  // Half a period in, so the first burst falls on a job under way rather than on its start.
  const double phase = std::fmod(t + 0.5 * burst_every_s, burst_every_s);
  return phase >= burst_every_s - length_s;
}

namespace {

struct Named {
  const char* name;
  CameraFaults faults;
};

std::vector<Named> table() {
  std::vector<Named> t;
  CameraFaults f;
  f.drop_rate = 0.1;
  t.push_back({"camera_drop_10pct", f});
  f = {};
  f.drop_burst_s = 2.0;
  t.push_back({"camera_drop_burst_2s", f});
  f = {};
  f.delay_s = 0.2;
  t.push_back({"camera_delay_200ms", f});
  f = {};
  f.freeze_burst_s = 2.0;
  t.push_back({"camera_frozen_2s", f});
  f = {};
  f.garbage_rate = 0.1;
  t.push_back({"camera_garbage_10pct", f});
  f = {};
  f.wrong_size_rate = 0.1;
  t.push_back({"camera_wrong_size_10pct", f});
  return t;
}

}  // namespace

std::optional<CameraFaults> camera_fault_named(const std::string& name) {
  for (const Named& n : table())
    if (name == n.name) return n.faults;
  return std::nullopt;
}

std::vector<std::string> camera_fault_names() {
  std::vector<std::string> names;
  for (const Named& n : table()) names.emplace_back(n.name);
  return names;
}

}  // namespace valved
