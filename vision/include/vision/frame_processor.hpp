#pragma once
/// vision::FrameProcessor: one camera's whole per-frame vision (LED detection, ROI test, pose,
/// the rim's refinement) for the daemon's vision threads, the lock-step runner (both through
/// valved::CameraPipeline) and valve-vision. Built once per camera with its buffers; process()
/// is allocation-free in fast mode with the POSIT pose, and allocates only inside OpenCV's
/// solvePnP with IPPE (and everywhere in paper detection mode).

#include <array>

#include <opencv2/core.hpp>

#include "vision/camera_model.hpp"
#include "vision/led_detector.hpp"
#include "vision/measurement.hpp"
#include "vision/pose_estimator.hpp"
#include "vision/rim_fit.hpp"

namespace vision {

struct FrameProcessorParams {
  LedDetectorParams detector;
  PoseEstimatorParams pose;
  bool rim_refine = true;  ///< normal and centre from the wheel's rim (RimFitter); false: LEDs only
  RimFitParams rim;
  std::array<double, 2> roi_band{0.4, 0.6};  ///< region R of Fig. 8 (fractions of the width)
  bool estimate_pose = true;                 ///< false: detection only (e.g. head search)
  bool use_previous_pose = true;             ///< break the mirror ambiguity with the last pose

  bool operator==(const FrameProcessorParams&) const = default;
};

class FrameProcessor {
 public:
  FrameProcessor(const CameraModel& camera, const FrameProcessorParams& params);

  /// Processes one BGR frame. stamp/sequence/camera fields are left for the caller. Never throws:
  /// an empty or wrongly sized frame (or an exception inside) gives kBadImage, and the first
  /// leaves tracking and the previous pose as they were; a frame without the LEDs or a pose
  /// forgets the previous pose.
  Measurement process(const cv::Mat& bgr);

  /// Forgets tracking and the previous pose (e.g. when the camera moves far or the target changes).
  void reset();

  /// Expected eta (camera frame) used to break the mirror ambiguity when there is no previous pose.
  void set_prior_normal(const Eigen::Vector3d& normal_cam) {
    prior_ = normal_cam;
    have_prior_ = true;
  }

  const LedDetection& last_detection() const { return detection_; }
  const ValvePose& last_pose() const { return pose_; }
  /// The last rim fit (valid when rim_refine and a pose was estimated).
  const RimFit& last_rim() const { return rim_.last(); }
  const CameraModel& camera() const { return camera_; }
  const FrameProcessorParams& params() const { return params_; }

 private:
  CameraModel camera_;
  FrameProcessorParams params_;
  LedDetector detector_;
  PoseEstimator estimator_;
  RimFitter rim_;
  LedDetection detection_;
  ValvePose pose_;
  ValvePose previous_;
  Eigen::Vector3d prior_ = -Eigen::Vector3d::UnitZ();
  bool have_prior_ = false;
};

}  // namespace vision
