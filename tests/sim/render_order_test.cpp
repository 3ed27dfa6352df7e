// The painter's order of the simulator's surfaces on a scene as valve-eval builds it: a wheel
// tilted on its stem at the far corner of a panel turned away from the head camera was drawn
// before its panel (judging by centres, the pair could not be ordered and the farther centre went
// first), so the head camera saw the panel where the wheel stands (schedule trial 22, seed 1).
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "sim/camera_renderer.hpp"
#include "sim/randomize_scene.hpp"
#include "sim/world.hpp"
#include "sim_fixture.hpp"

namespace {

// Whether the ray from the camera to p (camera frame) meets a panel of the scene before p.
bool panel_before(const sim::RenderScene& scene, const Eigen::Isometry3d& T_cam_world,
                  const Eigen::Vector3d& p) {
  for (const sim::RenderPanel& panel : scene.panels) {
    const Eigen::Isometry3d T = T_cam_world * panel.T_world_panel;
    const Eigen::Vector3d m = T.linear().col(2);
    const double den = m.dot(p);
    if (std::abs(den) < 1e-12) continue;
    const double t = m.dot(T.translation()) / den;
    if (t <= 0.0 || t >= 1.0) continue;
    const Eigen::Vector3d local = T.inverse() * (t * p);
    if (std::abs(local.x()) <= 0.5 * panel.width_m && std::abs(local.y()) <= 0.5 * panel.height_m)
      return true;
  }
  return false;
}

}  // namespace

TEST(RenderOrder, EveryWheelTheHeadCameraHasInViewShowsItsHub) {
  int checked = 0;
  for (const std::uint64_t seed : {22u, 1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u}) {
    const sim::Scene scene = sim::randomize_scene(sim_test::paper(), seed);
    sim::World world(sim_test::robot(), scene, seed);
    cv::Mat img;
    world.render(sim::CameraId::kHead, img);
    const sim::RenderScene& rs = world.render_scene();
    const Eigen::Isometry3d T_cam_world = world.true_camera(sim::CameraId::kHead).inverse();
    const sim::CameraRenderer projector{vision::CameraModel{}};
    for (std::size_t i = 0; i < rs.wheels.size(); ++i) {
      const Eigen::Vector3d hub = T_cam_world * rs.wheels[i].T_world_valve.translation();
      Eigen::Vector2d px;
      if (hub.z() <= 0.0 || !projector.project(hub, Eigen::Isometry3d::Identity(), px)) continue;
      if (px.x() < 2 || px.y() < 2 || px.x() > img.cols - 3 || px.y() > img.rows - 3) continue;
      if (panel_before(rs, T_cam_world, hub)) continue;  // truly hidden
      const cv::Vec3b c = img.at<cv::Vec3b>(static_cast<int>(px.y()), static_cast<int>(px.x()));
      // The hub is the wheel's paint lightened (red); panels and background are greys.
      EXPECT_GT(int(c[2]), int(c[0]) + 25) << "seed " << seed << " wheel " << i << " at " << px.transpose();
      ++checked;
    }
  }
  EXPECT_GE(checked, 20);
}
