#pragma once
/// vision::search_lit_valve: the Head Search step's question for one head-camera frame (sec. 4,
/// Fig. 8): is exactly one set of four lit LEDs in view, where, and is its centre inside the
/// region R (a vertical band of the image, given as fractions of the width)? RT-safe.

#include <array>

#include <Eigen/Core>

#include "vision/led_detection.hpp"

namespace vision {

struct LitValveSearch {
  bool one_valve = false;  ///< exactly one set of four lit LEDs (assumption A1 holds)
  DetectReason reason = DetectReason::kFewerThanFour;
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  ///< mean of the four LEDs [px]
  double centre_fraction = 0.0;  ///< centre_px.x / width: where in the sweep the valve is
  bool in_roi = false;           ///< the centre inside the band
};

/// roi_band: {left, right} fractions of the image width, 0 <= left < right <= 1.
LitValveSearch search_lit_valve(const LedDetection& detection, int image_width,
                                const std::array<double, 2>& roi_band);

}  // namespace vision
