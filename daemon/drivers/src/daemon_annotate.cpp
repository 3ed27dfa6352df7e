#include "daemon/drivers/daemon_annotate.hpp"

#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace valved {

void annotate_frame(const cv::Mat& bgr, bool head, const std::array<double, 2>& roi_band,
                    const vision::LedDetection& detection, const fsm::CameraObservation& o, const char* state,
                    cv::Mat& out) {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    out = cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
    cv::putText(out, "no frame", {20, 40}, cv::FONT_HERSHEY_SIMPLEX, 1.0, {0, 0, 255}, 2);
    return;
  }
  bgr.copyTo(out);
  const cv::Scalar kBand(255, 200, 0), kLed(0, 0, 255), kCentre(0, 255, 255), kText(255, 255, 255);
  if (head) {
    // Fig. 8: the region R, a vertical band of the head image the set must enter.
    const int u0 = static_cast<int>(std::lround(roi_band[0] * out.cols));
    const int u1 = static_cast<int>(std::lround(roi_band[1] * out.cols));
    cv::Mat overlay = out.clone();
    cv::rectangle(overlay, {u0, 0}, {u1, out.rows - 1}, kBand, cv::FILLED);
    cv::addWeighted(overlay, 0.18, out, 0.82, 0.0, out);
    cv::line(out, {u0, 0}, {u0, out.rows - 1}, kBand, 2);
    cv::line(out, {u1, 0}, {u1, out.rows - 1}, kBand, 2);
  }
  if (detection.found) {
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d& p = detection.points[static_cast<std::size_t>(i)];
      const Eigen::Vector2d& q = detection.points[static_cast<std::size_t>((i + 1) % 4)];
      cv::line(out, {static_cast<int>(p.x()), static_cast<int>(p.y())},
               {static_cast<int>(q.x()), static_cast<int>(q.y())}, kLed, 1, cv::LINE_AA);
      cv::circle(out, {static_cast<int>(p.x()), static_cast<int>(p.y())}, 9, kLed, 2, cv::LINE_AA);
    }
  }
  if (o.lit_sets > 0) {
    const cv::Point c(static_cast<int>(o.centre_u_px), static_cast<int>(o.centre_v_px));
    cv::drawMarker(out, c, kCentre, cv::MARKER_CROSS, 24, 2);
  }
  char line[200];
  std::snprintf(line, sizeof line, "t %.2f s  state %s  lit sets %d%s", o.capture_t, state, o.lit_sets,
                head ? (o.in_roi ? "  in R" : "  not in R") : "");
  cv::putText(out, line, {12, 28}, cv::FONT_HERSHEY_SIMPLEX, 0.7, kText, 2);
  if (o.has_pose) {
    std::snprintf(line, sizeof line, "p_cam [%.3f %.3f %.3f] m  alpha %.1f  beta %.1f  phi %.1f deg",
                  o.p_cam.x(), o.p_cam.y(), o.p_cam.z(), o.alpha * 180.0 / M_PI, o.beta * 180.0 / M_PI,
                  o.phi * 180.0 / M_PI);
    cv::putText(out, line, {12, 56}, cv::FONT_HERSHEY_SIMPLEX, 0.6, kText, 2);
  }
}

}  // namespace valved
