#include "daemon/drivers/camera_pipeline.hpp"

namespace valved {

vision::FrameProcessorParams frame_params(const VisionConfig& v, const ProcedureConfig& procedure,
                                          bool head) {
  vision::FrameProcessorParams p;
  vision::LedDetectorParams& d = p.detector;
  d.square_tolerance = head ? v.head_square_tolerance : v.square_tolerance;
  d.mode = v.detector == "paper" ? vision::DetectorMode::kPaper : vision::DetectorMode::kFast;
  d.canny_low = v.canny_low;
  d.canny_high = v.canny_high;
  d.led_radius_min_px = v.led_radius_min_px;
  d.led_radius_max_px = v.led_radius_max_px;
  d.min_solidity = v.min_solidity;
  d.led_square_side_m = v.led_square_side_m;
  d.track_window_scale = v.track_window_scale;
  p.pose.method = v.pose == "posit" ? vision::PoseMethod::kCoplanarPosit : vision::PoseMethod::kIppeSquare;
  p.pose.square_side_m = v.led_square_side_m;
  p.pose.led_front_m = v.led_front_m;
  // A grey paint is refused by the config for wheel_plane: rim; unused, the defaults stand in.
  p.rim_refine = !head && v.wheel_plane == "rim";
  if (p.rim_refine) {
    p.rim.rim_radius_m = v.rim_radius_m;
    p.rim.rim_thickness_m = v.rim_thickness_m;
    p.rim.rim_bgr = v.rim_bgr;
    p.rim.square_side_m = v.led_square_side_m;
    p.rim.led_front_m = v.led_front_m;
  }
  p.roi_band = procedure.roi_band;
  return p;
}

CameraPipeline::CameraPipeline(const CameraConfig& camera, const VisionConfig& vision,
                               const ProcedureConfig& procedure, bool head)
    : processor_(camera, frame_params(vision, procedure, head)) {}

namespace {

// FNV-1a over every 97th byte of a continuous frame (about 40 000 of a 1280x800 BGR image): with a
// sensor's noise two real frames never agree on all of them.
std::uint64_t sampled_hash(const cv::Mat& bgr) noexcept {
  if (bgr.empty() || !bgr.isContinuous()) return 0;
  const std::size_t n = bgr.total() * bgr.elemSize();
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < n; i += 97) {
    h ^= bgr.data[i];
    h *= 1099511628211ULL;
  }
  return h == 0 ? 1 : h;
}

}  // namespace

fsm::CameraObservation CameraPipeline::process(const cv::Mat& bgr, double capture_t,
                                               std::uint64_t seq) noexcept {
  fsm::CameraObservation o;
  o.seq = seq;
  o.capture_t = capture_t;
  const vision::Measurement m = processor_.process(bgr);
  o.frame_ok = m.reason != vision::DetectReason::kBadImage;
  if (o.frame_ok) {
    const std::uint64_t h = sampled_hash(bgr);
    if (h != 0 && h == last_hash_) {
      o.capture_t = first_capture_t_;
      ++repeated_;
    } else {
      last_hash_ = h;
      first_capture_t_ = capture_t;
    }
  }
  if (m.reason == vision::DetectReason::kAmbiguous) o.lit_sets = 2;
  if (!m.found) return o;
  o.lit_sets = 1;
  o.centre_u_px = m.centre_px[0];
  o.centre_v_px = m.centre_px[1];
  o.in_roi = m.in_roi;
  if (!m.pose_valid) return o;
  const vision::ValvePose& pose = processor_.last_pose();
  o.has_pose = true;
  o.p_cam = pose.position_cam;
  o.n_cam = pose.normal_cam;
  // The first LED of the model square (top-left, (-s/2, s/2)) as a direction from the centre.
  o.led_cam = (pose.R_cam_valve * Eigen::Vector3d(-1.0, 1.0, 0.0)).normalized();
  o.alpha = pose.alpha_rad;
  o.beta = pose.beta_rad;
  o.phi = pose.phi_rad;
  return o;
}

}  // namespace valved
