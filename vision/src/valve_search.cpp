#include "vision/valve_search.hpp"

namespace vision {

LitValveSearch search_lit_valve(const LedDetection& d, int width, const std::array<double, 2>& band) {
  LitValveSearch s;
  s.reason = d.reason;
  s.one_valve = d.found;
  if (!d.found || width <= 0) return s;
  s.centre_px = 0.25 * (d.points[0] + d.points[1] + d.points[2] + d.points[3]);
  s.centre_fraction = s.centre_px.x() / width;
  s.in_roi = true;
  for (const auto& p : d.points) {
    const double f = p.x() / width;
    s.in_roi = s.in_roi && f >= band[0] && f <= band[1];
  }
  return s;
}

}  // namespace vision
