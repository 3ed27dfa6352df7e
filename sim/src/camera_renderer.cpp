#include "sim/camera_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace sim {

namespace {

constexpr int kMaxPoly = 192;     // vertices after clipping and subdivision
constexpr double kNear = 0.02;    // near clipping plane [m]
constexpr int kRimSegments = 48;  // per half of the rim tube
constexpr int kHubSegments = 24;
constexpr std::size_t kNoiseSlack = std::size_t{1} << 20;
constexpr int kMaxGlowWindow = 512;
constexpr double kOccludeFraction = 0.995;  // hits nearer than this fraction of the range hide

struct Poly {
  std::array<Eigen::Vector3d, kMaxPoly> v;
  int n = 0;
};

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Unit noise, sigma 32 levels (Irwin-Hall of four bytes: near-Gaussian, bounded), from one seed:
// entry i depends on i alone, so one field of the largest size asked serves every renderer. Made
// once per process: it costs a quarter of a second, and the lock-step runner builds three
// renderers per trial.
std::shared_ptr<const std::vector<std::int8_t>> unit_noise(std::size_t n) {
  static std::mutex mutex;
  static std::shared_ptr<const std::vector<std::int8_t>> field;
  const std::lock_guard<std::mutex> lock(mutex);
  if (field && field->size() >= n) return field;
  auto f = std::make_shared<std::vector<std::int8_t>>(n);
  std::uint64_t state = 0x5EED5EED12345678ull;
  for (std::size_t i = 0; i < n; i += 2) {
    const std::uint64_t r = splitmix64(state);
    for (std::size_t j = 0; j < 2 && i + j < n; ++j) {
      const std::uint64_t q = r >> (32 * j);
      const int s = static_cast<int>(q & 255) + static_cast<int>((q >> 8) & 255) +
                    static_cast<int>((q >> 16) & 255) + static_cast<int>((q >> 24) & 255) - 510;
      const double v = s * (32.0 / 147.8);
      (*f)[i + j] = static_cast<std::int8_t>(std::clamp(std::lround(v), -127L, 127L));
    }
  }
  field = std::move(f);
  return field;
}

// Sutherland-Hodgman against the half-space plane.head<3>().dot(p) + plane(3) >= 0.
void clip_polygon(const Poly& in, const Eigen::Vector4d& plane, Poly& out) {
  out.n = 0;
  if (in.n == 0) return;
  for (int i = 0; i < in.n; ++i) {
    const Eigen::Vector3d& a = in.v[static_cast<std::size_t>(i)];
    const Eigen::Vector3d& b = in.v[static_cast<std::size_t>((i + 1) % in.n)];
    const double da = plane.head<3>().dot(a) + plane(3);
    const double db = plane.head<3>().dot(b) + plane(3);
    if (da >= 0.0 && out.n < kMaxPoly) out.v[static_cast<std::size_t>(out.n++)] = a;
    if ((da >= 0.0) != (db >= 0.0) && out.n < kMaxPoly) {
      const double s = da / (da - db);
      out.v[static_cast<std::size_t>(out.n++)] = a + s * (b - a);
    }
  }
}

inline std::uint8_t sat_u8(double v) {
  return static_cast<std::uint8_t>(v <= 0.0 ? 0.0 : (v >= 255.0 ? 255.0 : v + 0.5));
}

}  // namespace

CameraRenderer::CameraRenderer(const vision::CameraModel& intrinsics) : k_(intrinsics) {
  if (k_.width <= 0 || k_.height <= 0 || !(k_.fx > 0.0) || !(k_.fy > 0.0)) {
    throw std::invalid_argument("CameraRenderer: width, height, fx and fy must be positive");
  }
  distorted_ = std::any_of(k_.distortion.begin(), k_.distortion.end(), [](double v) { return v != 0.0; });

  // Frustum for clipping: the undistorted image corners with a margin, limited to where the
  // distortion polynomial is still monotonic (beyond it points would fold back into view).
  double corner = 0.0;
  for (double u : {0.0, static_cast<double>(k_.width)}) {
    for (double v : {0.0, static_cast<double>(k_.height)}) {
      const double xd = (u - k_.cx) / k_.fx, yd = (v - k_.cy) / k_.fy;
      double x = xd, y = yd;
      const auto& D = k_.distortion;
      for (int it = 0; it < 20 && distorted_; ++it) {
        const double r2 = x * x + y * y;
        const double radial = 1 + D[0] * r2 + D[1] * r2 * r2 + D[4] * r2 * r2 * r2;
        const double dx = 2 * D[2] * x * y + D[3] * (r2 + 2 * x * x);
        const double dy = D[2] * (r2 + 2 * y * y) + 2 * D[3] * x * y;
        x = (xd - dx) / radial;
        y = (yd - dy) / radial;
      }
      corner = std::max({corner, std::abs(x), std::abs(y)});
    }
  }
  max_tan_ = 1.5 * corner;
  if (distorted_) {
    const auto& D = k_.distortion;
    double r_valid = 1e9;
    for (double r = 0.01; r < 10.0; r += 0.01) {
      const double r2 = r * r;
      const double deriv = 1 + 3 * D[0] * r2 + 5 * D[1] * r2 * r2 + 7 * D[4] * r2 * r2 * r2;
      if (deriv <= 0.05) {
        r_valid = r;
        break;
      }
    }
    max_tan_ = std::max(corner * 1.02, std::min(max_tan_, 0.95 * r_valid / std::sqrt(2.0)));
  }

  noise_size_ = static_cast<std::size_t>(k_.width) * static_cast<std::size_t>(k_.height) * 3 + kNoiseSlack;
  noise_ = unit_noise(noise_size_);
  surfaces_.reserve(256);
  order_.reserve(256);
  before_.reserve(256 * 256);
  row_pattern_.resize(static_cast<std::size_t>(3 * k_.width));
}

bool CameraRenderer::project_cam(const Eigen::Vector3d& p, Eigen::Vector2d& px) const {
  if (!(p.z() > 0.0)) return false;
  double x = p.x() / p.z(), y = p.y() / p.z();
  if (distorted_) {
    const auto& D = k_.distortion;
    const double r2 = x * x + y * y;
    const double radial = 1 + D[0] * r2 + D[1] * r2 * r2 + D[4] * r2 * r2 * r2;
    const double xd = x * radial + 2 * D[2] * x * y + D[3] * (r2 + 2 * x * x);
    const double yd = y * radial + D[2] * (r2 + 2 * y * y) + 2 * D[3] * x * y;
    x = xd;
    y = yd;
  }
  px = Eigen::Vector2d(k_.fx * x + k_.cx, k_.fy * y + k_.cy);
  return true;
}

bool CameraRenderer::project(const Eigen::Vector3d& p_world, const Eigen::Isometry3d& T_world_cam,
                             Eigen::Vector2d& px) const {
  return project_cam(T_world_cam.inverse() * p_world, px);
}

Eigen::Vector3d CameraRenderer::haze_mix(const Eigen::Vector3d& bgr, double depth) const {
  if (cond_->haze <= 0.0) return bgr;
  const double t = std::pow(std::clamp(1.0 - cond_->haze, 0.0, 1.0), std::max(depth, 0.0));
  return bgr * t + cond_->haze_bgr * (1.0 - t);
}

Eigen::Vector3d CameraRenderer::shade(const Eigen::Vector3d& albedo, const Eigen::Vector3d& normal_cam,
                                      const Eigen::Vector3d& light_cam, double depth) const {
  // Lambert plus ambient; the default ambient (0.6) gives a surface facing the light its albedo.
  const double lam = std::max(0.0, normal_cam.dot(light_cam));
  const double gain = cond_->exposure * cond_->ambient / 0.6 * (0.45 + 0.55 * lam);
  Eigen::Vector3d c = (albedo * gain).cwiseMax(0.0).cwiseMin(255.0);
  return haze_mix(c, depth);
}

void CameraRenderer::add_planar_polygon(const Eigen::Vector3d* pts, int n, const Eigen::Vector3d& normal_cam,
                                        const Eigen::Vector3d& bgr, int subdivide, cv::Mat& img) const {
  (void)normal_cam;
  Poly a, b;
  a.n = std::min(n, kMaxPoly);
  for (int i = 0; i < a.n; ++i) a.v[static_cast<std::size_t>(i)] = pts[i];
  const Eigen::Vector4d planes[5] = {{0, 0, 1, -kNear},
                                     {-1, 0, max_tan_, 0},
                                     {1, 0, max_tan_, 0},
                                     {0, -1, max_tan_, 0},
                                     {0, 1, max_tan_, 0}};
  Poly* src = &a;
  Poly* dst = &b;
  for (const auto& pl : planes) {
    clip_polygon(*src, pl, *dst);
    std::swap(src, dst);
    if (src->n < 3) return;
  }
  std::array<Eigen::Vector2d, kMaxPoly> ip;
  int m = 0;
  const int sub = distorted_ ? std::max(1, subdivide) : 1;
  for (int i = 0; i < src->n && m < kMaxPoly; ++i) {
    const Eigen::Vector3d& p0 = src->v[static_cast<std::size_t>(i)];
    const Eigen::Vector3d& p1 = src->v[static_cast<std::size_t>((i + 1) % src->n)];
    for (int s = 0; s < sub && m < kMaxPoly; ++s) {
      const Eigen::Vector3d p = p0 + (p1 - p0) * (static_cast<double>(s) / sub);
      project_cam(p, ip[static_cast<std::size_t>(m++)]);
    }
  }
  if (m < 3) return;
  fill_convex(img, ip.data(), m, bgr);
}

void CameraRenderer::fill_convex(cv::Mat& img, const Eigen::Vector2d* p, int n,
                                 const Eigen::Vector3d& bgr) const {
  // Scanline fill of a convex polygon at pixel centres (integer coordinates), without
  // cv::fillConvexPoly, which allocates on every call. Slightly concave outlines (distorted
  // edges) fill their row-wise hull.
  double ymin = p[0].y(), ymax = p[0].y();
  for (int i = 1; i < n; ++i) {
    ymin = std::min(ymin, p[i].y());
    ymax = std::max(ymax, p[i].y());
  }
  const int v0 = std::max(0, static_cast<int>(std::ceil(ymin)));
  const int v1 = std::min(img.rows - 1, static_cast<int>(std::floor(ymax)));
  if (v0 > v1) return;
  const std::uint8_t c0 = sat_u8(bgr[0]), c1 = sat_u8(bgr[1]), c2 = sat_u8(bgr[2]);
  int du0 = img.cols, du1 = -1;
  std::uint8_t* const pattern = row_pattern_.data();
  int filled = 0;
  for (int v = v0; v <= v1; ++v) {
    double xl = 1e300, xr = -1e300;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d& a = p[i];
      const Eigen::Vector2d& b = p[(i + 1) % n];
      const double lo = std::min(a.y(), b.y()), hi = std::max(a.y(), b.y());
      if (v < lo || v > hi) continue;
      double x;
      if (hi - lo < 1e-12) {
        xl = std::min({xl, a.x(), b.x()});
        xr = std::max({xr, a.x(), b.x()});
        continue;
      }
      x = a.x() + (b.x() - a.x()) * ((v - a.y()) / (b.y() - a.y()));
      xl = std::min(xl, x);
      xr = std::max(xr, x);
    }
    if (xl > xr) continue;
    const int u0 = std::max(0, static_cast<int>(std::ceil(std::max(xl, -1e9))));
    const int u1 = std::min(img.cols - 1, static_cast<int>(std::floor(std::min(xr, 1e9))));
    if (u0 > u1) continue;
    du0 = std::min(du0, u0);
    du1 = std::max(du1, u1);
    // Rows are copied from a pattern of the colour (one vectorized copy instead of three byte
    // stores a pixel: panels cover most of a close frame); the pattern grows to the widest row.
    const int len = 3 * (u1 - u0 + 1);
    for (; filled < len; filled += 3) {
      pattern[filled] = c0;
      pattern[filled + 1] = c1;
      pattern[filled + 2] = c2;
    }
    std::memcpy(img.ptr<std::uint8_t>(v) + 3 * u0, pattern, static_cast<std::size_t>(len));
  }
  if (du1 >= du0) mark_dirty(du0, v0, du1, v1);
}

void CameraRenderer::collect_surfaces(const RenderScene& scene, const Eigen::Isometry3d& T_cam_world) {
  surfaces_.clear();
  for (std::size_t i = 0; i < scene.panels.size(); ++i) {
    const auto& p = scene.panels[i];
    Surface s;
    s.kind = Surface::kPanel;
    s.index = static_cast<int>(i);
    s.T_cam_obj = T_cam_world * p.T_world_panel;
    s.centre_cam = s.T_cam_obj.translation();
    s.normal_cam = s.T_cam_obj.linear().col(2);
    s.a = 0.5 * p.width_m;
    s.b = 0.5 * p.height_m;
    surfaces_.push_back(s);
  }
  for (std::size_t i = 0; i < scene.wheels.size(); ++i) {
    const auto& w = scene.wheels[i];
    Surface s;
    s.kind = Surface::kWheel;
    s.index = static_cast<int>(i);
    s.T_cam_obj = T_cam_world * w.T_world_valve;
    s.centre_cam = s.T_cam_obj.translation();
    s.normal_cam = s.T_cam_obj.linear().col(2);
    s.a = w.rim_radius_m - 0.5 * w.rim_thickness_m;
    s.b = w.rim_radius_m + 0.5 * w.rim_thickness_m;
    s.c = w.hub_radius_m;
    s.d = w.spoke_angle0_rad;
    s.e = 0.5 * w.spoke_width_m;
    s.spokes = w.spoke_count;
    surfaces_.push_back(s);
  }

  // Far-to-near order of planar surfaces (Newell's test): j goes before i when all of j lies on
  // the far side of i's plane, or all of i on the camera's side of j's plane. Judging by the
  // centres alone put a panel far aside, whose centre lay in front of a steeply tilted wheel's
  // plane, over that wheel. When neither holds (the two cross) the farther centre goes first.
  const int n = static_cast<int>(surfaces_.size());
  // The range of signed distances of surface i's points from j's plane, + on the camera's side.
  auto extent = [&](int i, int j) {
    const auto& si = surfaces_[static_cast<std::size_t>(i)];
    const auto& sj = surfaces_[static_cast<std::size_t>(j)];
    const double sign = -sj.normal_cam.dot(sj.centre_cam) >= 0.0 ? 1.0 : -1.0;
    const Eigen::Vector3d m = sign * sj.normal_cam;
    const double mid = m.dot(si.centre_cam - sj.centre_cam);
    const Eigen::Matrix3d& R = si.T_cam_obj.linear();
    const double spread = si.kind == Surface::kPanel
                              ? si.a * std::abs(m.dot(R.col(0))) + si.b * std::abs(m.dot(R.col(1)))
                              : si.b * std::sqrt(std::max(0.0, 1.0 - m.dot(R.col(2)) * m.dot(R.col(2))));
    return std::pair<double, double>(mid - spread, mid + spread);
  };
  constexpr double kEps = 1e-6;  // [m]: touching is not crossing
  auto behind = [&](int j, int i) { return extent(j, i).second <= kEps || extent(i, j).first >= -kEps; };
  before_.assign(static_cast<std::size_t>(n * n), 0);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i != j && behind(j, i) && !behind(i, j)) before_[static_cast<std::size_t>(i * n + j)] = 1;
    }
  }
  order_.clear();
  std::array<bool, 256> done{};
  for (int k = 0; k < n && k < 256; ++k) {
    int pick = -1;
    double pick_depth = -1e300;
    int fallback = -1;
    double fallback_depth = -1e300;
    for (int i = 0; i < n && i < 256; ++i) {
      if (done[static_cast<std::size_t>(i)]) continue;
      const double depth = surfaces_[static_cast<std::size_t>(i)].centre_cam.norm();
      if (depth > fallback_depth) {
        fallback_depth = depth;
        fallback = i;
      }
      bool ready = true;
      for (int j = 0; j < n && ready; ++j) {
        if (!done[static_cast<std::size_t>(j)] && before_[static_cast<std::size_t>(i * n + j)]) ready = false;
      }
      if (ready && depth > pick_depth) {
        pick_depth = depth;
        pick = i;
      }
    }
    if (pick < 0) pick = fallback;
    done[static_cast<std::size_t>(pick)] = true;
    order_.push_back(pick);
  }
}

void CameraRenderer::draw_surface(const Surface& s, const RenderScene& scene,
                                  const Eigen::Isometry3d& T_cam_world, cv::Mat& img) const {
  Eigen::Vector3d light_cam = T_cam_world.linear() * cond_->light_dir_world;
  if (light_cam.norm() > 0) light_cam.normalize();
  // The visible side: flip normals that face away from the camera.
  Eigen::Vector3d n = s.normal_cam;
  if (n.dot(-s.centre_cam) < 0.0) n = -n;
  const Eigen::Matrix3d& R = s.T_cam_obj.linear();
  const Eigen::Vector3d& o = s.T_cam_obj.translation();
  std::array<Eigen::Vector3d, 4> q;
  if (s.kind == Surface::kPanel) {
    const auto& p = scene.panels[static_cast<std::size_t>(s.index)];
    q[0] = o + R * Eigen::Vector3d(-s.a, -s.b, 0);
    q[1] = o + R * Eigen::Vector3d(s.a, -s.b, 0);
    q[2] = o + R * Eigen::Vector3d(s.a, s.b, 0);
    q[3] = o + R * Eigen::Vector3d(-s.a, s.b, 0);
    add_planar_polygon(q.data(), 4, n, shade(p.bgr, n, light_cam, o.norm()), 16, img);
    return;
  }
  const auto& w = scene.wheels[static_cast<std::size_t>(s.index)];
  const Eigen::Vector3d ex = R.col(0), ey = R.col(1);
  // Spokes: hub to the rim's inner edge, slightly darker than the rim (they sit behind it).
  for (int k = 0; k < s.spokes; ++k) {
    const double ang = s.d + 2.0 * M_PI * k / s.spokes;
    const Eigen::Vector3d along = std::cos(ang) * ex + std::sin(ang) * ey;
    const Eigen::Vector3d across = -std::sin(ang) * ex + std::cos(ang) * ey;
    const double r0 = 0.7 * s.c, r1 = 0.5 * (s.a + w.rim_radius_m);
    q[0] = o + r0 * along - s.e * across;
    q[1] = o + r1 * along - s.e * across;
    q[2] = o + r1 * along + s.e * across;
    q[3] = o + r0 * along + s.e * across;
    add_planar_polygon(q.data(), 4, n, shade(0.85 * w.bgr, n, light_cam, o.norm()), 4, img);
  }
  // Rim tube as two rings: the outer half's surface normal tilts outward, the inner half's
  // inward, which gives the tube its shading.
  const double rm = w.rim_radius_m;
  for (int half = 0; half < 2; ++half) {
    const double ra = half == 0 ? s.a : rm, rb = half == 0 ? rm : s.b;
    const double tilt = half == 0 ? -0.7 : 0.7;
    for (int k = 0; k < kRimSegments; ++k) {
      const double a0 = 2.0 * M_PI * k / kRimSegments, a1 = 2.0 * M_PI * (k + 1) / kRimSegments;
      const Eigen::Vector3d u0 = std::cos(a0) * ex + std::sin(a0) * ey;
      const Eigen::Vector3d u1 = std::cos(a1) * ex + std::sin(a1) * ey;
      q[0] = o + ra * u0;
      q[1] = o + rb * u0;
      q[2] = o + rb * u1;
      q[3] = o + ra * u1;
      const Eigen::Vector3d um = (u0 + u1).normalized();
      const Eigen::Vector3d nn = (n + tilt * um).normalized();
      add_planar_polygon(q.data(), 4, nn, shade(w.bgr, nn, light_cam, (q[0] + q[2]).norm() * 0.5), 1, img);
    }
  }
  std::array<Eigen::Vector3d, kHubSegments> hub;
  for (int k = 0; k < kHubSegments; ++k) {
    const double a0 = 2.0 * M_PI * k / kHubSegments;
    hub[static_cast<std::size_t>(k)] = o + s.c * (std::cos(a0) * ex + std::sin(a0) * ey);
  }
  add_planar_polygon(hub.data(), kHubSegments, n,
                     shade(0.7 * w.bgr + Eigen::Vector3d(30, 30, 30), n, light_cam, o.norm()), 1, img);
}

bool CameraRenderer::occluded(const Eigen::Vector3d& p) const {
  for (const Surface& s : surfaces_) {
    const double den = s.normal_cam.dot(p);
    if (std::abs(den) < 1e-12) continue;
    const double t = s.normal_cam.dot(s.centre_cam) / den;
    if (!(t > 0.0 && t < kOccludeFraction)) continue;
    const Eigen::Vector3d local = s.T_cam_obj.inverse() * (t * p);
    if (s.kind == Surface::kPanel) {
      if (std::abs(local.x()) <= s.a && std::abs(local.y()) <= s.b) return true;
      continue;
    }
    const double r = std::sqrt(local.x() * local.x() + local.y() * local.y());
    if ((r >= s.a && r <= s.b) || r <= s.c) return true;
    for (int k = 0; k < s.spokes; ++k) {
      const double ang = s.d + 2.0 * M_PI * k / s.spokes;
      const double along = local.x() * std::cos(ang) + local.y() * std::sin(ang);
      const double across = -local.x() * std::sin(ang) + local.y() * std::cos(ang);
      if (along >= 0.0 && along <= s.b && std::abs(across) <= s.e) return true;
    }
  }
  return false;
}

void CameraRenderer::draw_glow(cv::Mat& img, const Eigen::Vector2d& c, double core_r, double core_level,
                               double halo_sigma, const Eigen::Vector3d& halo_bgr, double halo_level) const {
  const HaloProfile profile = look_->halo_profile;
  // Where each profile falls below a level's rounding: 3.5 sigma (Gaussian), 6 s (exponential),
  // s + 3.5 s / 2 (flat top).
  const double reach = profile == HaloProfile::kGaussian      ? 3.5 * halo_sigma
                       : profile == HaloProfile::kExponential ? 6.0 * halo_sigma
                                                              : 2.75 * halo_sigma;
  const int half =
      std::min(kMaxGlowWindow / 2 - 1, static_cast<int>(std::ceil(std::max(core_r + 2.0, reach))));
  const int u0 = std::max(0, static_cast<int>(std::floor(c.x())) - half);
  const int u1 = std::min(img.cols - 1, static_cast<int>(std::floor(c.x())) + half + 1);
  const int v0 = std::max(0, static_cast<int>(std::floor(c.y())) - half);
  const int v1 = std::min(img.rows - 1, static_cast<int>(std::floor(c.y())) + half + 1);
  if (u0 > u1 || v0 > v1) return;
  mark_dirty(u0, v0, u1, v1);
  std::array<double, kMaxGlowWindow> gx, gy;
  const double inv = 1.0 / (2.0 * halo_sigma * halo_sigma);
  for (int u = u0; u <= u1; ++u) {
    const double d = u - c.x();
    gx[static_cast<std::size_t>(u - u0)] = std::exp(-d * d * inv);
  }
  for (int v = v0; v <= v1; ++v) {
    const double d = v - c.y();
    gy[static_cast<std::size_t>(v - v0)] = std::exp(-d * d * inv);
  }
  // The non-Gaussian profiles are radial, not separable: evaluated per pixel.
  auto radial = [&](double dist) {
    if (profile == HaloProfile::kExponential) return std::exp(-dist / halo_sigma);
    const double beyond = std::max(0.0, dist - halo_sigma);
    return std::exp(-beyond * beyond * (4.0 * inv));
  };
  const Eigen::Vector3d hb = halo_bgr / 255.0 * halo_level;
  const double core_reach = core_r + 0.75;
  for (int v = v0; v <= v1; ++v) {
    std::uint8_t* row = img.ptr<std::uint8_t>(v);
    const double dy = v - c.y();
    const double yv = gy[static_cast<std::size_t>(v - v0)];
    for (int u = u0; u <= u1; ++u) {
      const double dx = u - c.x();
      const double g = profile == HaloProfile::kGaussian ? yv * gx[static_cast<std::size_t>(u - u0)]
                                                         : radial(std::sqrt(dx * dx + dy * dy));
      double white = 0.0;
      if (std::abs(dx) < core_reach && std::abs(dy) < core_reach && core_level > 0.0) {
        const double dist = std::sqrt(dx * dx + dy * dy);
        white = core_level * std::clamp(core_r + 0.5 - dist, 0.0, 1.0);
      }
      std::uint8_t* px = row + 3 * u;
      px[0] = sat_u8(px[0] + white + g * hb[0]);
      px[1] = sat_u8(px[1] + white + g * hb[1]);
      px[2] = sat_u8(px[2] + white + g * hb[2]);
    }
  }
}

void CameraRenderer::draw_disc(cv::Mat& img, const Eigen::Vector2d& c, double r_px,
                               const Eigen::Vector2d& squash_dir, double squash,
                               const Eigen::Vector3d& bgr) const {
  // An anti-aliased ellipse: radius r_px, shortened by `squash` along squash_dir (a tilted disc).
  const int half = static_cast<int>(std::ceil(r_px + 1.0));
  const double inv_sq = 1.0 / std::max(squash, 0.05);
  for (int v = std::max(0, static_cast<int>(c.y()) - half);
       v <= std::min(img.rows - 1, static_cast<int>(c.y()) + half); ++v) {
    std::uint8_t* row = img.ptr<std::uint8_t>(v);
    for (int u = std::max(0, static_cast<int>(c.x()) - half);
         u <= std::min(img.cols - 1, static_cast<int>(c.x()) + half); ++u) {
      const Eigen::Vector2d d(u - c.x(), v - c.y());
      const double along = d.dot(squash_dir);
      const Eigen::Vector2d rest = d - along * squash_dir;
      const double dist = std::sqrt(rest.squaredNorm() + along * along * inv_sq * inv_sq);
      const double cov = std::clamp(r_px + 0.5 - dist, 0.0, 1.0);
      if (cov <= 0.0) continue;
      mark_dirty(u, v, u, v);
      for (int ch = 0; ch < 3; ++ch) row[3 * u + ch] = sat_u8(row[3 * u + ch] * (1.0 - cov) + bgr[ch] * cov);
    }
  }
}

void CameraRenderer::draw_ellipse_glow(cv::Mat& img, const Eigen::Vector2d& c, double sl, double ss,
                                       double angle, const Eigen::Vector3d& bgr) const {
  // e(dx, dy) = [dx dy] M [dx dy]^T, the glow's exponent in pixel axes.
  const double ca = std::cos(angle), sa = std::sin(angle);
  const double il = 1.0 / (2.0 * sl * sl), is = 1.0 / (2.0 * ss * ss);
  const double A = ca * ca * il + sa * sa * is, B = ca * sa * (il - is), C = sa * sa * il + ca * ca * is;
  // A channel adds g * bgr and rounds, so a pixel changes only where g * max(bgr) >= 0.5: pixels
  // beyond e_max are skipped and left out of the dirty rect, with the same image.
  const double peak = bgr.maxCoeff();
  if (!(peak >= 0.5)) return;
  const double e_max = std::min(12.0, std::log(2.0 * peak));
  const int half = std::min(kMaxGlowWindow / 2 - 1, static_cast<int>(std::ceil(3.5 * std::max(sl, ss))));
  // The ellipse e <= e_max spans +-sqrt(e_max (M^-1)_xx) in x, +-sqrt(e_max (M^-1)_yy) in y.
  const double reach_u = std::sqrt(2.0 * e_max * (sl * sl * ca * ca + ss * ss * sa * sa));
  const double reach_v = std::sqrt(2.0 * e_max * (sl * sl * sa * sa + ss * ss * ca * ca));
  const int cu = static_cast<int>(std::floor(c.x())), cv_ = static_cast<int>(std::floor(c.y()));
  const int u0 = std::max({0, cu - half, static_cast<int>(std::floor(c.x() - reach_u))});
  const int u1 = std::min({img.cols - 1, cu + half + 1, static_cast<int>(std::ceil(c.x() + reach_u))});
  const int v0 = std::max({0, cv_ - half, static_cast<int>(std::floor(c.y() - reach_v))});
  const int v1 = std::min({img.rows - 1, cv_ + half + 1, static_cast<int>(std::ceil(c.y() + reach_v))});
  if (u0 > u1 || v0 > v1) return;
  mark_dirty(u0, v0, u1, v1);
  const double step_ratio = std::exp(-2.0 * A);
  for (int v = v0; v <= v1; ++v) {
    const double dy = v - c.y();
    // The row's span where e <= e_max: A dx^2 + 2 B dy dx + C dy^2 - e_max <= 0.
    const double disc = B * B * dy * dy - A * (C * dy * dy - e_max);
    if (disc < 0.0) continue;
    const double root = std::sqrt(disc);
    const int ua = std::max(u0, static_cast<int>(std::ceil(c.x() + (-B * dy - root) / A)));
    const int ub = std::min(u1, static_cast<int>(std::floor(c.x() + (-B * dy + root) / A)));
    if (ua > ub) continue;
    // Along the row, exp(-e) is a Gaussian in dx: each step multiplies it by a ratio that itself
    // shrinks by exp(-2A), so the row costs two exp() instead of one per pixel.
    const double dx = ua - c.x();
    double g = std::exp(-(A * dx * dx + 2.0 * B * dx * dy + C * dy * dy));
    double ratio = std::exp(-(A * (2.0 * dx + 1.0) + 2.0 * B * dy));
    std::uint8_t* px = img.ptr<std::uint8_t>(v) + 3 * ua;
    for (int u = ua; u <= ub; ++u, px += 3) {
      px[0] = sat_u8(px[0] + g * bgr[0]);
      px[1] = sat_u8(px[1] + g * bgr[1]);
      px[2] = sat_u8(px[2] + g * bgr[2]);
      g *= ratio;
      ratio *= step_ratio;
    }
  }
}

void CameraRenderer::mark_dirty(int u0, int v0, int u1, int v1) const {
  const cv::Rect r = cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1) & cv::Rect(0, 0, k_.width, k_.height);
  if (r.area() > 0) dirty_ = dirty_.area() > 0 ? (dirty_ | r) : r;
}

void CameraRenderer::add_noise(cv::Mat& img, double sigma, std::uint64_t seed) {
  if (sigma != noise_sigma_) {
    // Rescale the unit field when sigma changes (a table pass, a few ms); frames then pay one
    // saturating pass.
    noise_scaled_.resize(noise_size_);
    std::array<std::int8_t, 256> lut{};
    for (int n = -128; n < 128; ++n) {
      const long v = std::lround(n * sigma / 32.0);
      lut[static_cast<std::size_t>(n + 128)] = static_cast<std::int8_t>(std::clamp(v, -128L, 127L));
    }
    const std::int8_t* unit = noise_->data();
    for (std::size_t i = 0; i < noise_size_; ++i)
      noise_scaled_[i] = lut[static_cast<std::size_t>(unit[i] + 128)];
    noise_sigma_ = sigma;
  }
  std::uint64_t state = seed ^ 0xA5A5A5A5DEADBEEFull;
  const std::int8_t* noise = noise_scaled_.data() + splitmix64(state) % kNoiseSlack;
  const auto row_bytes = static_cast<std::size_t>(img.cols) * 3;
  for (int v = 0; v < img.rows; ++v, noise += row_bytes) {
    std::uint8_t* p = img.ptr<std::uint8_t>(v);
    std::size_t i = 0;
#if defined(__SSE2__)
    // Saturating u8 + s8 in one pass: shifted to signed (x ^ 0x80 = x - 128), a signed saturating
    // add clamps x - 128 + n to [-128, 127], and shifting back gives clamp(x + n, 0, 255).
    const __m128i flip = _mm_set1_epi8(static_cast<char>(0x80));
    for (; i + 16 <= row_bytes; i += 16) {
      const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i));
      const __m128i n = _mm_loadu_si128(reinterpret_cast<const __m128i*>(noise + i));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(p + i),
                       _mm_xor_si128(_mm_adds_epi8(_mm_xor_si128(x, flip), n), flip));
    }
#endif
    for (; i < row_bytes; ++i) p[i] = static_cast<std::uint8_t>(std::clamp(p[i] + noise[i], 0, 255));
  }
}

void CameraRenderer::draw_glints(const RenderWheel& w, int wheel_index, const Eigen::Isometry3d& T_cam_world,
                                 cv::Mat& img) const {
  if (look_->glints_per_wheel <= 0) return;
  // Fixed per wheel (not per frame): a glint stays where the light and the rim put it.
  std::uint64_t state = (static_cast<std::uint64_t>(look_->glint_seed) << 32) ^
                        (0x9E3779B97F4A7C15ull * static_cast<std::uint64_t>(wheel_index + 1));
  const Eigen::Isometry3d T = T_cam_world * w.T_world_valve;
  const double haze = std::clamp(cond_->haze, 0.0, 1.0);
  for (int k = 0; k < look_->glints_per_wheel; ++k) {
    const double phi = 2.0 * M_PI * static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-53;
    const Eigen::Vector3d radial(std::cos(phi), std::sin(phi), 0.0);
    const Eigen::Vector3d p = T * (w.rim_radius_m * radial + Eigen::Vector3d(0, 0, 0.5 * w.rim_thickness_m));
    const Eigen::Vector3d along = T.linear() * Eigen::Vector3d(-std::sin(phi), std::cos(phi), 0.0);
    Eigen::Vector2d px, px2;
    if (p.z() <= kNear || !project_cam(p, px) || !project_cam(p + 0.01 * along, px2) || occluded(p)) continue;
    const Eigen::Vector2d d = px2 - px;
    const double t = haze > 0.0 ? std::pow(1.0 - haze, p.norm()) : 1.0;
    draw_ellipse_glow(
        img, px, std::max(look_->glint_length_px, look_->glint_width_px), look_->glint_width_px,
        std::atan2(d.y(), d.x()),
        Eigen::Vector3d::Constant(255.0 * 1.6 * look_->glint_intensity * cond_->exposure * t * vignette(px)));
  }
}

void CameraRenderer::add_motion_blur(cv::Mat& img) const {
  // A box of the blur's length along its angle, as a kernel splatted bilinearly from samples on
  // the segment; only the drawn part changes (the flat background does not).
  const double len = look_->motion_blur_px;
  const int half = static_cast<int>(std::ceil(0.5 * len)) + 1;
  const int size = 2 * half + 1;
  cv::Mat kernel = cv::Mat::zeros(size, size, CV_32F);
  const int samples = std::max(8, static_cast<int>(std::ceil(4.0 * len)));
  const double ca = std::cos(look_->motion_blur_angle), sa = std::sin(look_->motion_blur_angle);
  for (int i = 0; i < samples; ++i) {
    const double s = len * ((i + 0.5) / samples - 0.5);
    const double x = half + s * ca, y = half + s * sa;
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    const double fx = x - x0, fy = y - y0;
    kernel.at<float>(y0, x0) += static_cast<float>((1 - fx) * (1 - fy));
    kernel.at<float>(y0, x0 + 1) += static_cast<float>(fx * (1 - fy));
    kernel.at<float>(y0 + 1, x0) += static_cast<float>((1 - fx) * fy);
    kernel.at<float>(y0 + 1, x0 + 1) += static_cast<float>(fx * fy);
  }
  kernel /= static_cast<float>(samples);
  const cv::Rect roi =
      cv::Rect(dirty_.x - half, dirty_.y - half, dirty_.width + 2 * half, dirty_.height + 2 * half) &
      cv::Rect(0, 0, k_.width, k_.height);
  cv::Mat view = img(roi);
  cv::filter2D(view, view, -1, kernel, cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
}

double CameraRenderer::vignette(const Eigen::Vector2d& px) const {
  if (!(look_->vignetting > 0.0)) return 1.0;
  const double r2 = ((px.x() - k_.cx) * (px.x() - k_.cx) + (px.y() - k_.cy) * (px.y() - k_.cy)) / corner_r2();
  return std::clamp(1.0 - look_->vignetting * r2, 0.0, 1.0);
}

double CameraRenderer::corner_r2() const {
  const double du = std::max(k_.cx, k_.width - k_.cx), dv = std::max(k_.cy, k_.height - k_.cy);
  return du * du + dv * dv;
}

void CameraRenderer::add_vignetting(cv::Mat& img) {
  if (look_->vignetting != vignetting_) {
    // A 16-bit gain per pixel, made when the strength changes; frames pay one multiply pass.
    vignette_gain_.resize(static_cast<std::size_t>(k_.width) * static_cast<std::size_t>(k_.height));
    const double rc2 = corner_r2();
    for (int v = 0; v < k_.height; ++v) {
      for (int u = 0; u < k_.width; ++u) {
        const double r2 = ((u - k_.cx) * (u - k_.cx) + (v - k_.cy) * (v - k_.cy)) / rc2;
        const double g = std::clamp(1.0 - look_->vignetting * r2, 0.0, 1.0);
        vignette_gain_[static_cast<std::size_t>(v) * static_cast<std::size_t>(k_.width) +
                       static_cast<std::size_t>(u)] = static_cast<std::uint16_t>(std::lround(g * 65535.0));
      }
    }
    vignetting_ = look_->vignetting;
  }
  const std::uint16_t* gain = vignette_gain_.data();
  for (int v = 0; v < img.rows; ++v) {
    std::uint8_t* p = img.ptr<std::uint8_t>(v);
    for (int u = 0; u < img.cols; ++u, ++gain, p += 3) {
      const std::uint32_t g = *gain;
      p[0] = static_cast<std::uint8_t>((p[0] * g + 32767u) / 65535u);
      p[1] = static_cast<std::uint8_t>((p[1] * g + 32767u) / 65535u);
      p[2] = static_cast<std::uint8_t>((p[2] * g + 32767u) / 65535u);
    }
  }
}

void CameraRenderer::add_shot_noise(cv::Mat& img, double read_sigma, double shot, std::uint64_t seed) {
  if (read_sigma != shot_read_sigma_ || shot != shot_gain_) {
    // lut[level][unit + 128]: the unit field (sigma 32) scaled to this level's sigma,
    // sqrt(read^2 + shot x level), and added to the level, saturated.
    shot_lut_.resize(256 * 256);
    for (int level = 0; level < 256; ++level) {
      const double sigma = std::sqrt(read_sigma * read_sigma + shot * level);
      for (int n = -128; n < 128; ++n) {
        const long v = level + std::lround(n * sigma / 32.0);
        shot_lut_[static_cast<std::size_t>(level * 256 + n + 128)] =
            static_cast<std::uint8_t>(std::clamp(v, 0L, 255L));
      }
    }
    shot_read_sigma_ = read_sigma;
    shot_gain_ = shot;
  }
  std::uint64_t state = seed ^ 0xA5A5A5A5DEADBEEFull;
  const std::int8_t* noise = noise_->data() + splitmix64(state) % kNoiseSlack;
  const auto row_bytes = static_cast<std::size_t>(img.cols) * 3;
  const std::uint8_t* lut = shot_lut_.data();
  for (int v = 0; v < img.rows; ++v, noise += row_bytes) {
    std::uint8_t* p = img.ptr<std::uint8_t>(v);
    for (std::size_t i = 0; i < row_bytes; ++i) p[i] = lut[p[i] * 256 + noise[i] + 128];
  }
}

void CameraRenderer::render(const RenderScene& scene, const Eigen::Isometry3d& T_world_cam,
                            std::uint64_t seed, cv::Mat& out) {
  cond_ = &scene.conditions;
  look_ = &scene.appearance;
  out.create(k_.height, k_.width, CV_8UC3);
  const Eigen::Isometry3d T_cam_world = T_world_cam.inverse();
  const Eigen::Vector3d bg = haze_mix(scene.background_bgr * cond_->exposure, cond_->background_depth_m)
                                 .cwiseMax(0.0)
                                 .cwiseMin(255.0);
  {
    // cv::Mat::setTo allocates; fill one row, copy it down.
    const std::uint8_t b0 = sat_u8(bg[0]), b1 = sat_u8(bg[1]), b2 = sat_u8(bg[2]);
    std::uint8_t* first = out.ptr<std::uint8_t>(0);
    for (int u = 0; u < out.cols; ++u) {
      first[3 * u] = b0;
      first[3 * u + 1] = b1;
      first[3 * u + 2] = b2;
    }
    for (int v = 1; v < out.rows; ++v)
      std::memcpy(out.ptr<std::uint8_t>(v), first, static_cast<std::size_t>(out.cols) * 3);
  }
  dirty_ = cv::Rect();

  collect_surfaces(scene, T_cam_world);
  for (int i : order_) draw_surface(surfaces_[static_cast<std::size_t>(i)], scene, T_cam_world, out);
  // Vignetting is optical: it dims the light before the sensor clips it. Surfaces are dimmed per
  // pixel here; emitters (small) by the gain at their centre, so a bright core stays saturated.
  if (look_->vignetting > 0.0) add_vignetting(out);

  const double f = 0.5 * (k_.fx + k_.fy);
  const double haze = std::clamp(cond_->haze, 0.0, 1.0);
  auto transmit = [&](double depth) { return haze > 0.0 ? std::pow(1.0 - haze, depth) : 1.0; };
  const double margin = 64.0;
  auto in_view = [&](const Eigen::Vector2d& px) {
    return px.x() > -margin && px.y() > -margin && px.x() < k_.width + margin && px.y() < k_.height + margin;
  };

  for (const RenderReflection& r : scene.reflections) {
    const Eigen::Vector3d p = T_cam_world * r.p_world;
    Eigen::Vector2d px;
    if (p.z() <= kNear || !project_cam(p, px) || !in_view(px) || occluded(p)) continue;
    const double ss = std::max(0.7, f * r.radius_m / p.z() / 1.5);
    const double t = transmit(p.norm());
    draw_ellipse_glow(out, px, ss * std::max(1.0, r.elongation), ss, r.angle_rad,
                      r.bgr / 255.0 * (255.0 * 1.6 * r.intensity * cond_->exposure * t * vignette(px)));
  }
  for (const RenderLight& l : scene.lights) {
    const Eigen::Vector3d p = T_cam_world * l.p_world;
    Eigen::Vector2d px;
    if (p.z() <= kNear || !project_cam(p, px) || !in_view(px) || occluded(p)) continue;
    const double t = transmit(p.norm());
    const double r_px = std::max(1.0, f * l.radius_m / p.z());
    const double level = l.intensity * cond_->exposure * t * vignette(px);
    const double sigma = (1.5 * r_px + 2.0) * (1.0 + 1.5 * (1.0 - t)) * look_->halo_width_scale;
    draw_glow(out, px, r_px, 255.0 * 1.5 * level, sigma, l.bgr, 255.0 * 0.8 * level);
  }
  for (const RenderWheel& w : scene.wheels)
    draw_glints(w, static_cast<int>(&w - scene.wheels.data()), T_cam_world, out);
  if (look_->housing_radius_m > 0.0) {
    // Housings first: an LED's light falls on its neighbours' housings, not under them.
    Eigen::Vector3d light_cam = T_cam_world.linear() * cond_->light_dir_world;
    if (light_cam.norm() > 0) light_cam.normalize();
    for (const RenderLed& led : scene.leds) {
      const Eigen::Vector3d p = T_cam_world * led.p_world;
      Eigen::Vector2d px;
      if (p.z() <= kNear || !project_cam(p, px) || !in_view(px)) continue;
      const Eigen::Vector3d n = (T_cam_world.linear() * led.normal_world).normalized();
      const double cosv = n.dot(-p.normalized());
      if (cosv <= 0.0 || occluded(p)) continue;
      // The disc's image shortens along the projection of its normal.
      Eigen::Vector2d dir(n.x() - p.x() / p.z() * n.z(), n.y() - p.y() / p.z() * n.z());
      dir = dir.norm() > 1e-9 ? dir.normalized() : Eigen::Vector2d::UnitX();
      draw_disc(out, px, f * look_->housing_radius_m / p.z(), dir, cosv,
                shade(look_->housing_bgr, n, light_cam, p.norm()) * vignette(px));
    }
  }
  for (const RenderLed& led : scene.leds) {
    const Eigen::Vector3d p = T_cam_world * led.p_world;
    Eigen::Vector2d px;
    if (p.z() <= kNear || !project_cam(p, px) || !in_view(px)) continue;
    const Eigen::Vector3d n = T_cam_world.linear() * led.normal_world;
    const double cosv = n.normalized().dot(-p.normalized());
    if (cosv <= 0.0 || occluded(p)) continue;
    const double t = transmit(p.norm());
    const double r_px = std::max(look_->core_min_px, look_->core_scale * f * led.radius_m / p.z());
    if (led.lit) {
      const double level = led.intensity * (0.35 + 0.65 * cosv) * cond_->exposure * t * vignette(px);
      const double sigma = (1.0 * r_px + 1.5) * (1.0 + 1.5 * (1.0 - t)) * look_->halo_width_scale;
      draw_glow(out, px, r_px, 255.0 * 1.5 * level, sigma, led.bgr, 255.0 * 0.9 * level);
    } else {
      // A dark lens: blend a disc of the dimmed hue over what is behind.
      const Eigen::Vector3d col =
          haze_mix(0.3 * led.bgr * cond_->exposure + Eigen::Vector3d(15, 15, 15), p.norm()) * vignette(px);
      const int half = static_cast<int>(std::ceil(r_px + 1.0));
      for (int v = std::max(0, static_cast<int>(px.y()) - half);
           v <= std::min(out.rows - 1, static_cast<int>(px.y()) + half); ++v) {
        std::uint8_t* row = out.ptr<std::uint8_t>(v);
        for (int u = std::max(0, static_cast<int>(px.x()) - half);
             u <= std::min(out.cols - 1, static_cast<int>(px.x()) + half); ++u) {
          const double du = u - px.x(), dv = v - px.y();
          const double cov = std::clamp(r_px + 0.5 - std::sqrt(du * du + dv * dv), 0.0, 1.0);
          if (cov <= 0.0) continue;
          mark_dirty(u, v, u, v);
          for (int ch = 0; ch < 3; ++ch)
            row[3 * u + ch] = sat_u8(row[3 * u + ch] * (1.0 - cov) + col[ch] * cov);
        }
      }
    }
  }

  if (cond_->blur_sigma_px > 0.05 && dirty_.area() > 0) {
    // Blurring a flat background changes nothing, so only the drawn part is blurred (its
    // border pixels read the real neighbours: the ROI is not isolated).
    const int pad = static_cast<int>(std::ceil(4.0 * cond_->blur_sigma_px)) + 1;
    const cv::Rect roi =
        cv::Rect(dirty_.x - pad, dirty_.y - pad, dirty_.width + 2 * pad, dirty_.height + 2 * pad) &
        cv::Rect(0, 0, k_.width, k_.height);
    cv::Mat view = out(roi);
    // The taps within 3 sigma (OpenCV's own choice for 8-bit rounds a 0.5 px blur up to 5 taps
    // whose outer two weigh 0.03% together).
    const int ksize = 2 * std::max(1, static_cast<int>(std::floor(3.0 * cond_->blur_sigma_px))) + 1;
    cv::GaussianBlur(view, view, cv::Size(ksize, ksize), cond_->blur_sigma_px, cond_->blur_sigma_px,
                     cv::BORDER_REPLICATE);
  }
  if (look_->motion_blur_px >= 1.0 && dirty_.area() > 0) add_motion_blur(out);
  if (look_->shot_noise > 0.0) {
    add_shot_noise(out, cond_->noise_sigma, look_->shot_noise, seed);
  } else if (cond_->noise_sigma > 0.0) {
    add_noise(out, cond_->noise_sigma, seed);
  }
  cond_ = nullptr;
  look_ = nullptr;
}

}  // namespace sim
