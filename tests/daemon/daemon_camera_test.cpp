// The OpenCV camera backend on a synthetic video file (no camera on CI machines).
#include <filesystem>
#include <stdexcept>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <unistd.h>

#include "daemon/backends/camera/backend_opencv_camera.hpp"

namespace {

TEST(OpenCvCamera, ReadsAVideoFileWithIncreasingCaptureTimesThenReportsTheEnd) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("valved-camera-" + std::to_string(::getpid()) + ".avi"))
          .string();
  {
    cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 20.0, cv::Size(320, 240));
    ASSERT_TRUE(w.isOpened()) << "no MJPG writer";
    for (int i = 0; i < 10; ++i) {
      cv::Mat f(240, 320, CV_8UC3, cv::Scalar(20, 20, 20));
      cv::circle(f, {30 + 25 * i, 120}, 10, {255, 255, 255}, cv::FILLED);
      w.write(f);
    }
  }
  valved::CameraConfig cfg;
  cfg.device = path;
  cfg.width = 320;
  cfg.height = 240;
  const valved::DaemonClock clock;
  valved::OpenCvCamera cam(cfg, clock);
  cv::Mat frame;
  double t = 0.0, last_t = -1.0;
  int frames = 0;
  while (cam.grab(frame, t)) {
    ASSERT_EQ(frame.type(), CV_8UC3);
    EXPECT_EQ(frame.cols, 320);
    EXPECT_EQ(frame.rows, 240);
    EXPECT_GE(t, last_t);
    // The bright disc moves right frame by frame: the frames are the file's, in order.
    cv::Mat grey;
    cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
    cv::Point max_at;
    cv::minMaxLoc(grey, nullptr, nullptr, nullptr, &max_at);
    EXPECT_NEAR(max_at.x, 30 + 25 * frames, 12) << "frame " << frames;
    last_t = t;
    ++frames;
  }
  EXPECT_EQ(frames, 10);
  EXPECT_TRUE(frame.empty());
  cam.close();
  EXPECT_FALSE(cam.grab(frame, t));
  std::filesystem::remove(path);
}

TEST(OpenCvCamera, AMissingDeviceIsAClearError) {
  valved::CameraConfig cfg;
  cfg.device = "/nonexistent/camera.avi";
  const valved::DaemonClock clock;
  try {
    valved::OpenCvCamera cam(cfg, clock);
    FAIL() << "opened a missing device";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/camera.avi"), std::string::npos) << e.what();
  }
}

}  // namespace
