// The paper's LED detection (sec. 3.1, steps 1-4), kept faithful as the reference mode.
#include <opencv2/imgproc.hpp>

#include "square_fit.hpp"
#include "vision/led_detector.hpp"

namespace vision {

LedDetection LedDetector::detect_paper(const cv::Mat& bgr) {
  LedDetection res;
  // Step 1: CIE Luv. Step 2: the third ("V") channel.
  cv::cvtColor(bgr, luv_, cv::COLOR_BGR2Luv);
  cv::extractChannel(luv_, v_, 2);
  // Step 3: Canny with mu1, mu2. Its first stage, the 2D Gaussian that attenuates noise, is
  // ours: cv::Canny starts at the gradient.
  const cv::Mat* v = &v_;
  if (params_.paper_blur_kernel_px > 0) {
    const int k = params_.paper_blur_kernel_px;
    cv::GaussianBlur(v_, smooth_, cv::Size(k, k), params_.paper_blur_sigma_px, params_.paper_blur_sigma_px,
                     cv::BORDER_REPLICATE);
    v = &smooth_;
  }
  cv::Canny(*v, edges_, params_.canny_low, params_.canny_high);
  // Step 4: contours kept by the feasible radius range and the solidity condition.
  cv::findContours(edges_, contours_, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  centroids_.clear();
  for (const auto& c : contours_) {
    if (c.size() < 3) continue;
    cv::Point2f centre;
    float radius = 0.0f;
    cv::minEnclosingCircle(c, centre, radius);
    if (radius < params_.led_radius_min_px || radius > params_.led_radius_max_px) continue;
    cv::convexHull(c, hull_);
    const double hull_area = cv::contourArea(hull_);
    if (hull_area <= 0.0) continue;
    const double solidity = cv::contourArea(c) / hull_area;
    if (solidity < params_.min_solidity) continue;
    const cv::Moments m = cv::moments(c);
    centroids_.emplace_back(m.m00 > 0 ? Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00)
                                      : Eigen::Vector2d(centre.x, centre.y));
  }
  // Several contours per LED: merge the centroids of one LED by their mean.
  merged_.clear();
  merged_count_.clear();
  for (const auto& p : centroids_) {
    bool joined = false;
    for (std::size_t i = 0; i < merged_.size() && !joined; ++i) {
      if ((merged_[i] - p).norm() < params_.merge_distance_px) {
        merged_[i] = (merged_[i] * merged_count_[i] + p) / (merged_count_[i] + 1);
        ++merged_count_[i];
        joined = true;
      }
    }
    if (!joined) {
      merged_.push_back(p);
      merged_count_.push_back(1);
    }
  }
  res.candidates = static_cast<int>(merged_.size());
  if (merged_.size() < 4) {
    res.reason = DetectReason::kFewerThanFour;
    return res;
  }
  if (merged_.size() > 4) {
    res.reason = DetectReason::kAmbiguous;
    return res;
  }
  std::array<Eigen::Vector2d, 4> px{merged_[0], merged_[1], merged_[2], merged_[3]};
  if (!detail::order_square(px)) {
    res.reason = DetectReason::kNotASquare;
    return res;
  }
  res.points = px;
  res.found = true;
  res.reason = DetectReason::kFound;
  return res;
}

}  // namespace vision
