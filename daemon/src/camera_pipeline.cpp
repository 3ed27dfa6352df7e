#include "daemon/camera_pipeline.hpp"

namespace valved {

vision::CameraModel to_camera_model(const CameraConfig& c) noexcept {
  vision::CameraModel m;
  m.width = c.width;
  m.height = c.height;
  m.fx = c.fx;
  m.fy = c.fy;
  m.cx = c.cx;
  m.cy = c.cy;
  m.distortion = c.distortion;
  return m;
}

vision::LedDetectorParams detector_params(const VisionConfig& v, bool head) {
  vision::LedDetectorParams p;
  p.square_tolerance = head ? v.head_square_tolerance : v.square_tolerance;
  p.mode = v.detector == "paper" ? vision::DetectorMode::kPaper : vision::DetectorMode::kFast;
  p.canny_low = v.canny_low;
  p.canny_high = v.canny_high;
  p.led_radius_min_px = v.led_radius_min_px;
  p.led_radius_max_px = v.led_radius_max_px;
  p.min_solidity = v.min_solidity;
  p.led_square_side_m = v.led_square_side_m;
  p.track_window_scale = v.track_window_scale;
  return p;
}

vision::PoseEstimatorParams pose_params(const VisionConfig& v) {
  vision::PoseEstimatorParams p;
  p.method = v.pose == "posit" ? vision::PoseMethod::kCoplanarPosit : vision::PoseMethod::kIppeSquare;
  p.square_side_m = v.led_square_side_m;
  p.led_front_m = v.led_front_m;
  return p;
}

namespace {

vision::RimFitParams rim_params(const VisionConfig& v) {
  vision::RimFitParams p;
  p.rim_radius_m = v.rim_radius_m;
  p.rim_thickness_m = v.rim_thickness_m;
  p.rim_bgr = v.rim_bgr;
  p.square_side_m = v.led_square_side_m;
  p.led_front_m = v.led_front_m;
  return p;
}

}  // namespace

CameraPipeline::CameraPipeline(const CameraConfig& camera, const VisionConfig& vision,
                               const ProcedureConfig& procedure, bool head)
    : model_(to_camera_model(camera)),
      detector_(model_, detector_params(vision, head)),
      estimator_(model_, pose_params(vision)),
      // A grey paint is refused by the config for wheel_plane: rim; unused, the defaults stand in.
      rim_(model_, !head && vision.wheel_plane == "rim" ? rim_params(vision) : vision::RimFitParams{}),
      use_rim_(!head && vision.wheel_plane == "rim"),
      roi_lo_px_(procedure.roi_band[0] * camera.width),
      roi_hi_px_(procedure.roi_band[1] * camera.width) {}

void CameraPipeline::reset() noexcept {
  detector_.reset_tracking();
  have_previous_ = false;
}

fsm::CameraObservation CameraPipeline::process(const cv::Mat& bgr, double capture_t,
                                               std::uint64_t seq) noexcept {
  fsm::CameraObservation o;
  o.seq = seq;
  o.capture_t = capture_t;
  if (bgr.empty() || bgr.type() != CV_8UC3 || bgr.cols != model_.width || bgr.rows != model_.height) {
    detection_ = {};
    detection_.reason = vision::DetectReason::kBadImage;
    return o;
  }
  try {
    detection_ = detector_.detect(bgr);
  } catch (...) {
    detection_ = {};
    detection_.reason = vision::DetectReason::kBadImage;
    return o;
  }
  o.frame_ok = detection_.reason != vision::DetectReason::kBadImage;
  if (detection_.reason == vision::DetectReason::kAmbiguous) o.lit_sets = 2;
  if (!detection_.found) {
    have_previous_ = false;
    return o;
  }
  o.lit_sets = 1;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& p : detection_.points) centre += 0.25 * p;
  o.centre_u_px = centre.x();
  o.centre_v_px = centre.y();
  o.in_roi = centre.x() >= roi_lo_px_ && centre.x() <= roi_hi_px_;
  bool ok = false;
  try {
    ok = estimator_.estimate(detection_.points, pose_, have_previous_ ? &previous_ : nullptr, nullptr);
    if (ok && use_rim_) {
      vision::ValvePose refined;
      if (rim_.refine(bgr, pose_, detection_.points, refined)) pose_ = refined;
    }
  } catch (...) {
    ok = false;
  }
  if (!ok || !pose_.position_cam.allFinite() || !pose_.normal_cam.allFinite()) {
    have_previous_ = false;
    return o;
  }
  previous_ = pose_;
  have_previous_ = true;
  o.has_pose = true;
  o.p_cam = pose_.position_cam;
  o.n_cam = pose_.normal_cam;
  // The first LED of the model square (top-left, (-s/2, s/2)) as a direction from the centre.
  o.led_cam = (pose_.R_cam_valve * Eigen::Vector3d(-1.0, 1.0, 0.0)).normalized();
  o.alpha = pose_.alpha_rad;
  o.beta = pose_.beta_rad;
  o.phi = pose_.phi_rad;
  return o;
}

}  // namespace valved
