#pragma once
/// valved::CameraPipeline: what one vision thread (or the lock-step runner) does with a frame of
/// one camera: vision::FrameProcessor (LED detection of sec. 3.1, pose of sec. 3.2, the
/// region-of-interest test of Fig. 8) configured from the config, its result turned into the
/// fsm::CameraObservation the control core takes. On the hand cameras the wheel's plane and
/// centre come from its rim (vision::RimFitter) when vision.wheel_plane is "rim", the roll from
/// the LEDs. One per camera; not thread-safe; preallocated by its detector.

#include <opencv2/core.hpp>

#include "daemon/config/config.hpp"
#include "fsm/camera_observation.hpp"
#include "vision/camera_model.hpp"
#include "vision/frame_processor.hpp"

namespace valved {

/// The frame processor's parameters for the head camera or a hand camera (their square
/// tolerances differ; the head's has no rim refinement).
vision::FrameProcessorParams frame_params(const VisionConfig& v, const ProcedureConfig& procedure, bool head);

class CameraPipeline {
 public:
  /// `head`: the head camera (identification only: a looser square test, see VisionConfig).
  CameraPipeline(const CameraConfig& camera, const VisionConfig& vision, const ProcedureConfig& procedure,
                 bool head = false);

  /// Processes one frame captured at `capture_t` [s]. A missing, empty or wrongly sized frame
  /// gives an observation with frame_ok = false; it never throws. A frame identical to the one
  /// before (a frozen driver handing the same buffer again: a sensor's noise never repeats) keeps
  /// the first one's capture time, so the core ages it as what it is and never takes it for a
  /// view from where the arm is now.
  fsm::CameraObservation process(const cv::Mat& bgr, double capture_t, std::uint64_t seq) noexcept;
  /// Frames taken for repeats of the one before.
  std::uint64_t repeated_frames() const noexcept { return repeated_; }

  /// The last detection (for annotation and tools).
  const vision::LedDetection& last_detection() const noexcept { return processor_.last_detection(); }
  const vision::ValvePose& last_pose() const noexcept { return processor_.last_pose(); }
  /// The last rim fit (hand cameras with vision.wheel_plane = rim).
  const vision::RimFit& last_rim() const noexcept { return processor_.last_rim(); }
  const vision::CameraModel& camera() const noexcept { return processor_.camera(); }
  /// What the frame processor was built with (drivers must agree on it).
  const vision::FrameProcessorParams& params() const noexcept { return processor_.params(); }
  /// Forgets tracking and the previous pose (a new target).
  void reset() noexcept { processor_.reset(); }

 private:
  vision::FrameProcessor processor_;
  std::uint64_t last_hash_ = 0;  ///< of the last good frame's sampled pixels (0: none yet)
  double first_capture_t_ = 0.0;  ///< when the image last_hash_ describes was first captured
  std::uint64_t repeated_ = 0;
};

}  // namespace valved
