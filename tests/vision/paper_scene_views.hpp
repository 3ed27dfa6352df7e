#pragma once
/// Test support: hand-camera frames of the paper scene (etc/scenes/paper.yaml, randomized as
/// valve-eval's trials are, by sim::randomize_scene) with the lit valve's true LED pixels. The simulator's
/// world gives the scene (panels, every wheel, distractor lamps, glare, conditions); the camera is placed by
/// hand, as the arm would hold it in steps 3-5 of sec. 4, and rendered with the hand camera's
/// intrinsics. Needs valved_sim_loaders (the scene and robot loaders) and VALVED_SOURCE_DIR.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "sim/camera_renderer.hpp"
#include "sim/randomize_scene.hpp"
#include "sim/world.hpp"

namespace testing_support {

/// One rendered view and its ground truth.
struct SceneView {
  std::array<Eigen::Vector2d, 4> truth{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                       Eigen::Vector2d::Zero(),
                                       Eigen::Vector2d::Zero()};  ///< the lit valve's LED centres [px]
  /// Every LED projects at least 8 px inside the image and its core is drawn there (no nearer
  /// surface hides it): a detector can see all four.
  bool all_visible = false;
};

class PaperSceneViews {
 public:
  /// The paper scene randomized with `scene_seed` (valve poses, LED placement errors); the
  /// world's own seed is the same.
  explicit PaperSceneViews(std::uint64_t scene_seed)
      : robot_(valved::load_robot_description(VALVED_SOURCE_DIR "/etc/robot/baxter.yaml")),
        scene_(sim::randomize_scene(valved::load_scene(VALVED_SOURCE_DIR "/etc/scenes/paper.yaml", robot_),
                                    scene_seed)),
        world_(std::make_unique<sim::World>(robot_, scene_, scene_seed)),
        renderer_(vision::CameraModel{}) {}

  int valve_count() const { return world_->valve_count(); }

  /// Lights valve v alone (the paper's assumption A1: one lit valve at a time).
  void light(int v) {
    for (int i = 0; i < world_->valve_count(); ++i) world_->set_valve_lit(i, i == v);
    lit_ = v;
  }

  /// The wheel's frame of the lit valve in the base frame (z = its axis, towards the robot).
  Eigen::Isometry3d wheel() const { return world_->valve_truth(lit_, sim::CameraId::kLeftHand).T_base_wheel; }

  /// A camera at `position` (base frame) looking at `look_at`, rolled by `roll` about its view
  /// axis from "image up = base up": the OpenCV optical frame (z forward, x right, y down).
  static Eigen::Isometry3d look_at(const Eigen::Vector3d& position, const Eigen::Vector3d& look_at,
                                   double roll) {
    const Eigen::Vector3d z = (look_at - position).normalized();
    Eigen::Vector3d up = Eigen::Vector3d::UnitZ() - z * z.z();
    if (up.norm() < 1e-6) up = Eigen::Vector3d::UnitX() - z * z.x();
    const Eigen::Vector3d y = -up.normalized();
    Eigen::Matrix3d r;
    r.col(0) = y.cross(z);
    r.col(1) = y;
    r.col(2) = z;
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = r * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    t.translation() = position;
    return t;
  }

  /// Renders the scene seen from T_base_cam (noise seeded by `seed`) into `out`, with the
  /// scene's sensor noise or, when noise_sigma >= 0, that much [grey levels].
  SceneView render(const Eigen::Isometry3d& T_base_cam, std::uint64_t seed, cv::Mat& out,
                   double noise_sigma = -1.0) {
    if (noise_sigma < 0.0) {
      renderer_.render(world_->render_scene(), T_base_cam, seed, out);
    } else {
      sim::RenderScene noisier = world_->render_scene();
      noisier.conditions.noise_sigma = noise_sigma;
      renderer_.render(noisier, T_base_cam, seed, out);
    }
    SceneView view;
    const sim::ValveTruth t = world_->valve_truth(lit_, sim::CameraId::kLeftHand);
    view.all_visible = true;
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector2d& px = view.truth[static_cast<std::size_t>(k)];
      constexpr double kMargin = 8.0;
      if (!renderer_.project(t.leds_base[static_cast<std::size_t>(k)], T_base_cam, px) || px.x() < kMargin ||
          px.y() < kMargin || px.x() > out.cols - 1 - kMargin || px.y() > out.rows - 1 - kMargin) {
        view.all_visible = false;
        continue;
      }
      // A drawn core is saturated white at its centre; a hidden LED is not drawn at all.
      const int u0 = static_cast<int>(std::lround(px.x())), v0 = static_cast<int>(std::lround(px.y()));
      int darkest = 0;
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const cv::Vec3b c = out.at<cv::Vec3b>(v0 + dv, u0 + du);
          darkest += std::min({c[0], c[1], c[2]});
        }
      }
      if (darkest < 9 * 200) view.all_visible = false;
    }
    return view;
  }

 private:
  kinematics::RobotDescription robot_;
  sim::Scene scene_;
  std::unique_ptr<sim::World> world_;
  sim::CameraRenderer renderer_;
  int lit_ = 0;
};

}  // namespace testing_support
