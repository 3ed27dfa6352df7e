#pragma once
/// vision::CameraModel: a calibrated pinhole camera with OpenCV's distortion model
/// (k1 k2 p1 p2 k3). Pixels are (u right, v down); the camera frame is the OpenCV optical frame
/// (z forward, x right, y down). Every member is RT-safe (no allocation, no throw).

#include <array>

#include <Eigen/Core>

namespace vision {

struct CameraModel {
  int width = 1280;   ///< [px]
  int height = 800;   ///< [px]
  double fx = 402.3;  ///< [px] (the paper's calibration, sec. 5.1)
  double fy = 402.3;
  double cx = 669.6;
  double cy = 404.3;
  std::array<double, 5> distortion{0.0, 0.0, 0.0, 0.0, 0.0};  ///< k1 k2 p1 p2 k3

  bool operator==(const CameraModel&) const = default;

  /// True when any distortion coefficient is non-zero.
  bool distorted() const;

  /// Distorted pixel of a point in the camera frame; false when z <= 0.
  bool project(const Eigen::Vector3d& p_cam, Eigen::Vector2d& px) const;

  /// Normalized, undistorted image coordinates (x/z, y/z) of a pixel (iterative inverse).
  Eigen::Vector2d normalize(const Eigen::Vector2d& px) const;

  /// The pixel an ideal (distortion-free) camera with the same K would see.
  Eigen::Vector2d undistort_pixel(const Eigen::Vector2d& px) const;

  /// Whether a pixel lies inside the image.
  bool contains(const Eigen::Vector2d& px) const {
    return px.x() >= 0.0 && px.y() >= 0.0 && px.x() < width && px.y() < height;
  }
};

}  // namespace vision
