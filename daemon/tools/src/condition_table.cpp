#include "daemon/tools/condition_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace valved {

namespace {

struct Numeric {
  const char* name;
  double first, last, step;  // bin edges first, first + step, ..., last
  double TrialConditions::*value;
};

std::string edge(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return b;
}

}  // namespace

std::vector<ConditionBin> bin_conditions(const std::vector<TrialConditions>& trials,
                                         const std::vector<bool>& succeeded) {
  static const Numeric kNumeric[] = {
      {"azimuth_deg", -90.0, 90.0, 30.0, &TrialConditions::azimuth_deg},
      {"height_m", -0.3, 0.6, 0.1, &TrialConditions::height_m},
      {"tilt_deg", 0.0, 60.0, 10.0, &TrialConditions::tilt_deg},
      {"haze", 0.0, 0.3, 0.05, &TrialConditions::haze},
      {"placement_error_mm", 0.0, 3.0, 0.5, &TrialConditions::placement_error_mm},
  };
  std::vector<ConditionBin> out;
  auto add_numeric = [&](const Numeric& n) {
    const int bins = static_cast<int>(std::lround((n.last - n.first) / n.step));
    std::vector<ConditionBin> row(static_cast<std::size_t>(bins));
    for (int b = 0; b < bins; ++b) {
      ConditionBin& c = row[static_cast<std::size_t>(b)];
      c.condition = n.name;
      c.lo = n.first + b * n.step;
      c.hi = c.lo + n.step;
      c.bin = edge(c.lo) + ".." + edge(c.hi);
    }
    for (std::size_t i = 0; i < trials.size(); ++i) {
      if (!trials[i].known) continue;
      const double v = trials[i].*n.value;
      const int b = std::clamp(static_cast<int>(std::floor((v - n.first) / n.step)), 0, bins - 1);
      ++row[static_cast<std::size_t>(b)].trials;
      if (i < succeeded.size() && succeeded[i]) ++row[static_cast<std::size_t>(b)].successes;
    }
    for (ConditionBin& c : row) {
      if (c.trials > 0) out.push_back(c);
    }
  };
  for (int k = 0; k < 3; ++k) add_numeric(kNumeric[k]);
  std::map<std::string, ConditionBin> colours;
  for (std::size_t i = 0; i < trials.size(); ++i) {
    if (!trials[i].known) continue;
    ConditionBin& c = colours[trials[i].led_colour];
    c.condition = "led_colour";
    c.bin = trials[i].led_colour;
    ++c.trials;
    if (i < succeeded.size() && succeeded[i]) ++c.successes;
  }
  for (auto& [name, c] : colours) out.push_back(c);
  for (int k = 3; k < 5; ++k) add_numeric(kNumeric[k]);
  return out;
}

std::string condition_csv(const std::vector<ConditionBin>& bins) {
  std::string s = "condition,bin,lo,hi,trials,successes,success_rate\n";
  for (const ConditionBin& b : bins) {
    char rate[32];
    std::snprintf(rate, sizeof rate, "%.4f",
                  b.trials > 0 ? static_cast<double>(b.successes) / b.trials : 0.0);
    s += b.condition + "," + b.bin + "," + edge(b.lo) + "," + edge(b.hi) + "," + std::to_string(b.trials) +
         "," + std::to_string(b.successes) + "," + rate + "\n";
  }
  return s;
}

}  // namespace valved
