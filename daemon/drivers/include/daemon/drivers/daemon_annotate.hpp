#pragma once
/// Annotated camera frames as in the paper's Fig. 8: the region R (the ROI band of the head
/// camera), the detected LEDs and their centre, the pose angles and the state. For the demo's
/// output folder and debugging; not for the control path (it allocates).

#include <array>

#include <opencv2/core.hpp>

#include "fsm/camera_observation.hpp"
#include "vision/led_detection.hpp"

namespace valved {

/// Draws onto a copy of bgr into out. head: draw the ROI band (fractions of the width).
void annotate_frame(const cv::Mat& bgr, bool head, const std::array<double, 2>& roi_band,
                    const vision::LedDetection& detection, const fsm::CameraObservation& observation,
                    const char* state, cv::Mat& out);

}  // namespace valved
