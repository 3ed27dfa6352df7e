#pragma once
/// sim::CameraRenderer: a fast, deterministic software camera for the simulator and the vision
/// tests. One instance per camera; it preallocates its buffers (noise field, draw lists) once,
/// so render() on a frame of the configured size neither reallocates the image nor the lists
/// (unless a scene outgrows the reserved capacity: 256 surfaces, 64 emitters).
///
/// Model. Surfaces (panels, wheels: rim, spokes, hub) are flat-shaded with Lambert plus ambient
/// and drawn far to near (plane-side ordering), so nearer geometry hides farther. Emitters
/// (LEDs, distractor lights, reflections) are added on top; an emitter whose centre is hidden by
/// a nearer surface is not drawn. A lit LED is an anti-aliased saturated white disc of its
/// projected radius plus a Gaussian halo of its colour, radially symmetric about the projection
/// of its centre, so the brightness-weighted centroid of its core is that projection. Haze mixes
/// every colour with the veil by its depth: c' = c t + veil (1 - t), t = (1 - haze)^depth, and
/// widens emitter halos. Then blur, then Gaussian noise. Distortion (k1 k2 p1 p2 k3, OpenCV's
/// model) is applied to every projected vertex and emitter centre (edges subdivided), so
/// distorted frames need no remap.
///
/// The camera is a vision::CameraModel, the one the vision pipeline and the core use.
///
/// The scene's sim::Appearance varies that look (halo profiles and widths, core sizes, LED housings,
/// rim glints, motion blur after the optical blur, vignetting, shot noise); its defaults draw
/// exactly the model above.
///
/// Threading: render() uses no shared state; one renderer must not be used by two threads.

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "sim/render_scene.hpp"
#include "vision/camera_model.hpp"

namespace sim {

class CameraRenderer {
 public:
  /// Throws std::invalid_argument on a non-positive size or focal length.
  explicit CameraRenderer(const vision::CameraModel& intrinsics);

  /// Renders the scene seen from T_world_cam, the camera's OpenCV optical frame in the world
  /// (z forward along the view, x right, y down in the image), into out_bgr (CV_8UC3,
  /// height x width; reallocated only if it has another size or type). Deterministic for a
  /// seed (the seed picks the noise field).
  void render(const RenderScene& scene, const Eigen::Isometry3d& T_world_cam, std::uint64_t seed,
              cv::Mat& out_bgr);

  /// Ideal (distorted, noise-free) pixel of a world point; false when it is behind the camera.
  bool project(const Eigen::Vector3d& p_world, const Eigen::Isometry3d& T_world_cam,
               Eigen::Vector2d& px) const;

  /// Pixel of a point given in the camera frame; false when z <= 0.
  bool project_cam(const Eigen::Vector3d& p_cam, Eigen::Vector2d& px) const;

  const vision::CameraModel& intrinsics() const { return k_; }

 private:
  /// A panel or a wheel in the camera frame (for ordering and occlusion).
  struct Surface {
    enum Kind { kPanel, kWheel } kind = kPanel;
    int index = 0;
    Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();
    Eigen::Vector3d centre_cam = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal_cam = Eigen::Vector3d::UnitZ();
    double a = 0, b = 0, c = 0, d = 0, e = 0;  ///< panel half-sizes, or the wheel's radii
    int spokes = 0;
  };

  void add_planar_polygon(const Eigen::Vector3d* pts_cam, int n, const Eigen::Vector3d& normal_cam,
                          const Eigen::Vector3d& bgr, int subdivide, cv::Mat& img) const;
  void collect_surfaces(const RenderScene& scene, const Eigen::Isometry3d& T_cam_world);
  void draw_surface(const Surface& s, const RenderScene& scene, const Eigen::Isometry3d& T_cam_world,
                    cv::Mat& img) const;
  bool occluded(const Eigen::Vector3d& p_cam) const;
  void draw_glow(cv::Mat& img, const Eigen::Vector2d& c, double core_r, double core_level, double halo_sigma,
                 const Eigen::Vector3d& halo_bgr, double halo_level) const;
  void draw_disc(cv::Mat& img, const Eigen::Vector2d& c, double r_px, const Eigen::Vector2d& squash_dir,
                 double squash, const Eigen::Vector3d& bgr) const;
  void draw_glints(const RenderWheel& w, int wheel_index, const Eigen::Isometry3d& T_cam_world,
                   cv::Mat& img) const;
  void add_motion_blur(cv::Mat& img) const;
  void add_vignetting(cv::Mat& img);
  double vignette(const Eigen::Vector2d& px) const;  ///< the vignetting gain at a pixel (1: none)
  double corner_r2() const;                          ///< squared distance, principal point -> farthest corner
  void add_shot_noise(cv::Mat& img, double read_sigma, double shot, std::uint64_t seed);
  void draw_ellipse_glow(cv::Mat& img, const Eigen::Vector2d& c, double sigma_long, double sigma_short,
                         double angle, const Eigen::Vector3d& bgr) const;
  void add_noise(cv::Mat& img, double sigma, std::uint64_t seed);
  void mark_dirty(int u0, int v0, int u1, int v1) const;
  void fill_convex(cv::Mat& img, const Eigen::Vector2d* p, int n, const Eigen::Vector3d& bgr) const;
  Eigen::Vector3d shade(const Eigen::Vector3d& albedo, const Eigen::Vector3d& normal_cam,
                        const Eigen::Vector3d& light_cam, double depth) const;
  Eigen::Vector3d haze_mix(const Eigen::Vector3d& bgr, double depth) const;

  vision::CameraModel k_;
  bool distorted_ = false;
  double max_tan_ = 0.0;  ///< frustum half-width (normalized coords) used for clipping
  /// Unit field, sigma = 32 levels, clipped to +-127; shared by every renderer (one seed), of
  /// at least noise_size_ entries.
  std::shared_ptr<const std::vector<std::int8_t>> noise_;
  std::size_t noise_size_ = 0;
  std::vector<std::int8_t> noise_scaled_;  ///< noise_ scaled to noise_sigma_ [grey levels]
  double noise_sigma_ = -1.0;
  mutable cv::Rect dirty_;  ///< what differs from the flat background (the only part blur changes)
  std::vector<Surface> surfaces_;
  std::vector<int> order_;
  std::vector<std::uint8_t> before_;
  mutable std::vector<std::uint8_t> row_pattern_;  ///< fill_convex's row of one colour (3 x width)
  const RenderConditions* cond_ = nullptr;         ///< valid during render()
  const Appearance* look_ = nullptr;               ///< valid during render()
  std::vector<std::uint16_t> vignette_gain_;       ///< per pixel, for vignetting_
  double vignetting_ = 0.0;
  std::vector<std::uint8_t> shot_lut_;  ///< [level][unit noise + 128] -> noisy level
  double shot_read_sigma_ = -1.0, shot_gain_ = -1.0;
};

}  // namespace sim
