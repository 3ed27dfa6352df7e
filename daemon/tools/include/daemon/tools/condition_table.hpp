#pragma once
/// valved::ConditionTable: a run's success rate against the conditions its trials were drawn
/// under (the lit valve's azimuth, height and tilt, the LED colour, haze, LED placement error),
/// as `valve-eval` writes it to by_condition.csv and by_condition.png. Plain std types: nothing
/// here knows the simulator.

#include <string>
#include <vector>

namespace valved {

/// What one trial was drawn under (its lit valve's).
struct TrialConditions {
  bool known = false;               ///< false: the trial was not set up; it is left out
  double azimuth_deg = 0.0;         ///< wheel centre about the base z axis, + to the left
  double height_m = 0.0;            ///< wheel centre height in the base frame
  double tilt_deg = 0.0;            ///< wheel axis from its panel's normal
  std::string led_colour;           ///< e.g. "green"
  double haze = 0.0;                ///< fraction of light lost per metre
  double placement_error_mm = 0.0;  ///< per-axis sigma of the LEDs' placement
};

/// One bin of one condition: a numeric range [lo, hi) or a category (lo = hi = 0).
struct ConditionBin {
  std::string
      condition;    ///< "azimuth_deg", "height_m", "tilt_deg", "led_colour", "haze", "placement_error_mm"
  std::string bin;  ///< "-30..0" or "red"
  double lo = 0.0;
  double hi = 0.0;
  long trials = 0;
  long successes = 0;
};

/// The bins with at least one trial, conditions in the order above, bins in increasing order
/// (categories by name). Values past the outer edges count in the outer bins.
std::vector<ConditionBin> bin_conditions(const std::vector<TrialConditions>& trials,
                                         const std::vector<bool>& succeeded);

/// by_condition.csv: a header line, then condition,bin,lo,hi,trials,successes,success_rate.
std::string condition_csv(const std::vector<ConditionBin>& bins);

}  // namespace valved
