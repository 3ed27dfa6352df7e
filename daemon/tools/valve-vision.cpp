// valve-vision: runs the vision module on image files, so frames from a real camera can be checked.
//   valve-vision detect [--mode fast|paper] [--pose ippe|posit] [--camera head|left_hand|right_hand]
//                       [--config FILE] IMAGE...
// Prints one JSON object per image (LED points, found and reason, pose, milliseconds). Exit 0 when
// every image was read, 2 on an unreadable or wrongly sized image or a usage error.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "daemon/config/config.hpp"
#include "daemon/drivers/camera_pipeline.hpp"
#include "vision/frame_processor.hpp"

namespace {

constexpr const char* kUsage =
    "usage: valve-vision detect [--mode fast|paper] [--pose ippe|posit]\n"
    "                           [--camera head|left_hand|right_hand] [--config FILE] IMAGE...\n";

int usage(const char* why) {
  std::fprintf(stderr, "valve-vision: %s\n%s", why, kUsage);
  return 2;
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    o += c;
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::printf("%sLED detection (sec. 3.1) and pose (sec. 3.2) on each image, as JSON on stdout.\n", kUsage);
    return 0;
  }
  if (argc < 2 || std::strcmp(argv[1], "detect") != 0) return usage("the only command is 'detect'");
  std::string mode, pose, camera = "left_hand", config_path = "etc/valved.yaml";
  std::vector<std::string> images;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    if (a == "--mode") {
      if (!value(mode) || (mode != "fast" && mode != "paper")) return usage("--mode must be fast or paper");
    } else if (a == "--pose") {
      if (!value(pose) || (pose != "ippe" && pose != "posit")) return usage("--pose must be ippe or posit");
    } else if (a == "--camera") {
      if (!value(camera) || (camera != "head" && camera != "left_hand" && camera != "right_hand")) {
        return usage("--camera must be head, left_hand or right_hand");
      }
    } else if (a == "--config") {
      if (!value(config_path)) return usage("--config needs a file");
    } else if (a.rfind("--", 0) == 0) {
      return usage(("unknown option " + a).c_str());
    } else {
      images.push_back(a);
    }
  }
  if (images.empty()) return usage("no images given");

  valved::Config config;
  try {
    config = valved::load_config(config_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "valve-vision: %s\n", e.what());
    return 2;
  }
  const valved::CameraConfig& cc = camera == "head"         ? config.cameras.head
                                   : camera == "right_hand" ? config.cameras.right_hand
                                                            : config.cameras.left_hand;
  const vision::CameraModel& cam = cc;
  // The daemon's own processing of that camera's frames (the head's square tolerance is its own,
  // the hand cameras' pose comes from the rim when the config says so).
  vision::FrameProcessorParams fp = valved::frame_params(config.vision, config.procedure, camera == "head");
  if (!mode.empty()) {
    fp.detector.mode = mode == "paper" ? vision::DetectorMode::kPaper : vision::DetectorMode::kFast;
  }
  fp.detector.tracking = false;  // every image on its own
  if (!pose.empty()) {
    fp.pose.method = pose == "posit" ? vision::PoseMethod::kCoplanarPosit : vision::PoseMethod::kIppeSquare;
  }
  vision::FrameProcessor proc(cam, fp);

  int rc = 0;
  for (const std::string& path : images) {
    std::FILE* probe = std::fopen(path.c_str(), "rb");  // a clear message instead of OpenCV's warning
    if (probe == nullptr) {
      std::fprintf(stderr, "valve-vision: %s: cannot open the file\n", path.c_str());
      rc = 2;
      continue;
    }
    std::fclose(probe);
    const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
    if (img.empty()) {
      std::fprintf(stderr, "valve-vision: %s: cannot read the image\n", path.c_str());
      rc = 2;
      continue;
    }
    if (img.cols != cam.width || img.rows != cam.height) {
      std::fprintf(stderr, "valve-vision: %s: image is %dx%d, camera %s is configured for %dx%d\n",
                   path.c_str(), img.cols, img.rows, camera.c_str(), cam.width, cam.height);
      rc = 2;
      continue;
    }
    proc.reset();  // no previous pose either
    const auto t0 = std::chrono::steady_clock::now();
    const vision::Measurement m = proc.process(img);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const vision::LedDetection& d = proc.last_detection();
    std::printf(
        "{\"image\": \"%s\", \"camera\": \"%s\", \"mode\": \"%s\", \"found\": %s, \"reason\": \"%s\", "
        "\"candidates\": %d, \"in_roi\": %s, \"leds_px\": [",
        json_escape(path).c_str(), camera.c_str(),
        fp.detector.mode == vision::DetectorMode::kPaper ? "paper" : "fast", d.found ? "true" : "false",
        vision::to_string(d.reason), d.candidates, m.in_roi ? "true" : "false");
    for (int i = 0; d.found && i < 4; ++i)
      std::printf("%s[%.3f, %.3f]", i ? ", " : "", d.points[i].x(), d.points[i].y());
    std::printf("], \"pose\": ");
    const vision::ValvePose& p = proc.last_pose();
    if (m.pose_valid) {
      std::printf(
          "{\"position_m\": [%.5f, %.5f, %.5f], \"normal\": [%.5f, %.5f, %.5f], \"distance_m\": %.5f, "
          "\"alpha_rad\": %.5f, \"beta_rad\": %.5f, \"gamma_rad\": %.5f, \"phi_rad\": %.5f, "
          "\"reprojection_px\": %.3f, \"ambiguous\": %s}",
          p.position_cam.x(), p.position_cam.y(), p.position_cam.z(), p.normal_cam.x(), p.normal_cam.y(),
          p.normal_cam.z(), p.distance_m, p.alpha_rad, p.beta_rad, p.gamma_rad, p.phi_rad, p.reprojection_px,
          p.ambiguous ? "true" : "false");
    } else {
      std::printf("null");
    }
    std::printf(", \"ms\": %.3f}\n", ms);
  }
  return rc;
}
