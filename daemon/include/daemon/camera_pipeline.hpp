#pragma once
/// valved::CameraPipeline: what one vision thread (or the lock-step runner) does with a frame of
/// one camera: LED detection (sec. 3.1), pose estimation (sec. 3.2) and the region-of-interest
/// test of Fig. 8, turned into the fsm::CameraObservation the control core takes. On the hand
/// cameras the wheel's plane and centre come from its rim (vision::RimFitter) when
/// vision.wheel_plane is "rim", the roll from the LEDs. One per camera;
/// not thread-safe; preallocated by its detector.

#include <opencv2/core.hpp>

#include "daemon/config.hpp"
#include "fsm/camera_observation.hpp"
#include "vision/camera_model.hpp"
#include "vision/led_detector.hpp"
#include "vision/pose_estimator.hpp"
#include "vision/rim_fit.hpp"

namespace valved {

/// The vision module's camera model from a camera's config section.
vision::CameraModel to_camera_model(const CameraConfig& c) noexcept;
/// The LED detector's parameters for the head camera or a hand camera (their square tolerances differ).
vision::LedDetectorParams detector_params(const VisionConfig& v, bool head);
/// The pose estimator's parameters.
vision::PoseEstimatorParams pose_params(const VisionConfig& v);

class CameraPipeline {
 public:
  /// `head`: the head camera (identification only: a looser square test, see VisionConfig).
  CameraPipeline(const CameraConfig& camera, const VisionConfig& vision, const ProcedureConfig& procedure,
                 bool head = false);

  /// Processes one frame captured at `capture_t` [s]. A missing, empty or wrongly sized frame
  /// gives an observation with frame_ok = false; it never throws.
  fsm::CameraObservation process(const cv::Mat& bgr, double capture_t, std::uint64_t seq) noexcept;

  /// The last detection (for annotation and tools).
  const vision::LedDetection& last_detection() const noexcept { return detection_; }
  const vision::ValvePose& last_pose() const noexcept { return pose_; }
  /// The last rim fit (hand cameras with vision.wheel_plane = rim).
  const vision::RimFit& last_rim() const noexcept { return rim_.last(); }
  const vision::CameraModel& camera() const noexcept { return model_; }
  /// Forgets tracking and the previous pose (a new target).
  void reset() noexcept;

 private:
  vision::CameraModel model_;
  vision::LedDetector detector_;
  vision::PoseEstimator estimator_;
  vision::RimFitter rim_;
  bool use_rim_;
  double roi_lo_px_, roi_hi_px_;
  vision::LedDetection detection_;
  vision::ValvePose pose_;
  vision::ValvePose previous_;
  bool have_previous_ = false;
};

}  // namespace valved
