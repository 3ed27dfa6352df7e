#include "vision/camera_model.hpp"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

TEST(CameraModel, ProjectionMatchesOpenCvWithDistortion) {
  vision::CameraModel c;
  c.distortion = {-0.25, 0.07, 0.0008, -0.0004, -0.01};
  const cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  std::vector<cv::Point3d> obj{{0.1, -0.05, 0.5}, {-0.3, 0.2, 0.6}, {0.2, 0.25, 0.4}};
  std::vector<cv::Point2d> ref;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, c.distortion, ref);
  for (std::size_t i = 0; i < obj.size(); ++i) {
    Eigen::Vector2d px;
    ASSERT_TRUE(c.project(Eigen::Vector3d(obj[i].x, obj[i].y, obj[i].z), px));
    EXPECT_NEAR(px.x(), ref[i].x, 1e-6);
    EXPECT_NEAR(px.y(), ref[i].y, 1e-6);
  }
}

TEST(CameraModel, NormalizeInvertsProjection) {
  vision::CameraModel c;
  c.distortion = {-0.25, 0.07, 0.0008, -0.0004, -0.01};
  for (double x : {-0.6, -0.2, 0.0, 0.3, 0.7}) {
    for (double y : {-0.5, 0.0, 0.4}) {
      Eigen::Vector2d px;
      ASSERT_TRUE(c.project(Eigen::Vector3d(x, y, 1.0), px));
      const Eigen::Vector2d n = c.normalize(px);
      EXPECT_NEAR(n.x(), x, 1e-7);
      EXPECT_NEAR(n.y(), y, 1e-7);
      const Eigen::Vector2d u = c.undistort_pixel(px);
      EXPECT_NEAR(u.x(), c.fx * x + c.cx, 1e-4);
    }
  }
}

TEST(CameraModel, PointsBehindTheCameraDoNotProject) {
  vision::CameraModel c;
  Eigen::Vector2d px;
  EXPECT_FALSE(c.project(Eigen::Vector3d(0, 0, -0.1), px));
  EXPECT_FALSE(c.project(Eigen::Vector3d(0, 0, 0), px));
  EXPECT_FALSE(c.distorted());
  EXPECT_TRUE(c.contains(Eigen::Vector2d(0, 0)));
  EXPECT_FALSE(c.contains(Eigen::Vector2d(1280, 10)));
}
