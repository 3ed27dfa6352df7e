#include "vision/frame_processor.hpp"

#include <Eigen/Geometry>

#include "vision/valve_search.hpp"

namespace vision {

FrameProcessor::FrameProcessor(const CameraModel& camera, const FrameProcessorParams& params)
    : camera_(camera),
      params_(params),
      detector_(camera, params.detector),
      estimator_(camera, params.pose),
      rim_(camera, params.rim) {}

void FrameProcessor::reset() {
  detector_.reset_tracking();
  previous_ = ValvePose{};
}

Measurement FrameProcessor::process(const cv::Mat& bgr) {
  Measurement m;
  pose_ = ValvePose{};
  // A frame that is not the camera's leaves the tracking and the previous pose as they were.
  if (bgr.empty() || bgr.type() != CV_8UC3 || bgr.cols != camera_.width || bgr.rows != camera_.height) {
    detection_ = LedDetection{};
    detection_.reason = DetectReason::kBadImage;
    m.reason = detection_.reason;
    return m;
  }
  try {
    detection_ = detector_.detect(bgr);
  } catch (...) {
    detection_ = LedDetection{};
    detection_.reason = DetectReason::kBadImage;
  }
  m.found = detection_.found;
  m.reason = detection_.reason;
  m.tracked = detection_.tracked;
  if (!detection_.found) {
    previous_ = ValvePose{};
    return m;
  }
  for (int i = 0; i < 4; ++i) m.points_px[i] = {detection_.points[i].x(), detection_.points[i].y()};
  const LitValveSearch s = search_lit_valve(detection_, camera_.width, params_.roi_band);
  m.centre_px = {s.centre_px.x(), s.centre_px.y()};
  m.in_roi = s.in_roi;
  if (!params_.estimate_pose) return m;
  const ValvePose* prev = params_.use_previous_pose && previous_.valid ? &previous_ : nullptr;
  bool ok = false;
  try {
    ok = estimator_.estimate(detection_.points, pose_, prev, have_prior_ ? &prior_ : nullptr);
    if (ok && params_.rim_refine) {
      ValvePose refined;
      if (rim_.refine(bgr, pose_, detection_.points, refined)) pose_ = refined;
    }
  } catch (...) {
    ok = false;
  }
  if (!ok || !pose_.position_cam.allFinite() || !pose_.normal_cam.allFinite()) {
    pose_.valid = false;
    previous_ = ValvePose{};
    return m;
  }
  previous_ = pose_;
  m.pose_valid = true;
  m.pose_ambiguous = pose_.ambiguous;
  m.position_m = {pose_.position_cam.x(), pose_.position_cam.y(), pose_.position_cam.z()};
  m.normal = {pose_.normal_cam.x(), pose_.normal_cam.y(), pose_.normal_cam.z()};
  const Eigen::Quaterniond q(pose_.R_cam_valve);
  m.q_cam_valve = {q.x(), q.y(), q.z(), q.w()};
  m.distance_m = pose_.distance_m;
  m.alpha_rad = pose_.alpha_rad;
  m.beta_rad = pose_.beta_rad;
  m.gamma_rad = pose_.gamma_rad;
  m.phi_rad = pose_.phi_rad;
  m.reprojection_px = pose_.reprojection_px;
  return m;
}

}  // namespace vision
