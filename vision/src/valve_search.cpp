#include "vision/valve_search.hpp"

namespace vision {

LitValveSearch search_lit_valve(const LedDetection& d, int width, const std::array<double, 2>& band) {
  LitValveSearch s;
  s.reason = d.reason;
  s.one_valve = d.found;
  if (!d.found || width <= 0) return s;
  for (const auto& p : d.points) s.centre_px += 0.25 * p;
  s.centre_fraction = s.centre_px.x() / width;
  s.in_roi = s.centre_px.x() >= band[0] * width && s.centre_px.x() <= band[1] * width;
  return s;
}

}  // namespace vision
