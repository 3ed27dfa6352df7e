#include "vision/led_detector.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "square_fit.hpp"

namespace vision {

namespace {

constexpr std::size_t kMaxBlobs = 512;
constexpr std::size_t kMaxCandidates = 24;
constexpr int kRingSamples = 16;
constexpr std::size_t kMaxValidQuads = 64;
constexpr std::size_t kMaxEdgePoints = 2048;

inline int min3(const std::uint8_t* p) {
  return std::min(p[0], std::min(p[1], p[2]));
}

/// The halo's chroma of a pixel for an LED colour (1 red, 2 green): that channel above the others.
inline int chroma(const std::uint8_t* p, int colour) {
  return colour == 1 ? p[2] - std::max(p[0], p[1]) : p[1] - std::max(p[0], p[2]);
}

/// Candidates for the fourth corner (camera frame) of a square of side s whose corners a, b, c
/// (b between the other two) are seen at normalized points: depths by Newton's method on
/// |AB| = |CB| = s and AB . CB = 0 from several starts around the weak-perspective depth, since
/// three points of a plane have more than one such solution (the P3P ambiguity). Returns how
/// many distinct ones were written to d_cam.
int fourth_corners(const Eigen::Vector2d& na, const Eigen::Vector2d& nb, const Eigen::Vector2d& nc, double s,
                   std::array<Eigen::Vector3d, 4>& d_cam) {
  const Eigen::Vector3d ra(na.x(), na.y(), 1.0), rb(nb.x(), nb.y(), 1.0), rc(nc.x(), nc.y(), 1.0);
  const double side_n = 0.5 * ((na - nb).norm() + (nc - nb).norm());
  if (!(side_n > 1e-9)) return 0;
  static constexpr std::array<std::array<double, 3>, 5> kStarts{
      {{1.0, 1.0, 1.0}, {0.8, 1.0, 1.25}, {1.25, 1.0, 0.8}, {1.25, 1.0, 1.25}, {0.8, 1.0, 0.8}}};
  int count = 0;
  for (const auto& st : kStarts) {
    Eigen::Vector3d z = (s / side_n) * Eigen::Vector3d(st[0], st[1], st[2]);
    for (int it = 0; it < 30; ++it) {
      const Eigen::Vector3d A = z(0) * ra, B = z(1) * rb, C = z(2) * rc;
      const Eigen::Vector3d ab = A - B, cb = C - B;
      const Eigen::Vector3d f(ab.squaredNorm() - s * s, cb.squaredNorm() - s * s, ab.dot(cb));
      Eigen::Matrix3d J;
      J << 2.0 * ab.dot(ra), -2.0 * ab.dot(rb), 0.0, 0.0, -2.0 * cb.dot(rb), 2.0 * cb.dot(rc), cb.dot(ra),
          -(ab + cb).dot(rb), ab.dot(rc);
      const Eigen::Vector3d step = J.fullPivLu().solve(f);
      if (!step.allFinite()) break;
      z -= step;
      if (step.norm() < 1e-9 * z.norm()) break;
    }
    if (!z.allFinite() || !(z.minCoeff() > 0.0)) continue;
    const Eigen::Vector3d A = z(0) * ra, B = z(1) * rb, C = z(2) * rc;
    if (std::abs((A - B).norm() - s) > 0.02 * s || std::abs((C - B).norm() - s) > 0.02 * s ||
        std::abs((A - B).dot(C - B)) > 0.02 * s * s) {
      continue;
    }
    const Eigen::Vector3d d = A + C - B;
    if (!(d.z() > 0.0)) continue;
    bool seen = false;
    for (int k = 0; k < count; ++k) seen = seen || (d / d.z() - d_cam[k] / d_cam[k].z()).norm() < 1e-3;
    if (!seen && count < 4) d_cam[static_cast<std::size_t>(count++)] = d;
  }
  return count;
}

}  // namespace

const char* to_string(DetectReason reason) {
  switch (reason) {
    case DetectReason::kFound:
      return "found";
    case DetectReason::kFewerThanFour:
      return "fewer_than_four";
    case DetectReason::kAmbiguous:
      return "ambiguous";
    case DetectReason::kNotASquare:
      return "not_a_square";
    case DetectReason::kBadImage:
      return "bad_image";
  }
  return "unknown";
}

LedDetector::LedDetector(const CameraModel& camera, const LedDetectorParams& params)
    : camera_(camera), params_(params) {
  if (camera_.width <= 0 || camera_.height <= 0) throw std::invalid_argument("LedDetector: bad image size");
  if (!(params_.led_radius_min_px > 0.0) || !(params_.led_radius_max_px > params_.led_radius_min_px)) {
    throw std::invalid_argument("LedDetector: need 0 < led_radius_min_px < led_radius_max_px");
  }
  if (params_.core_level < 1 || params_.core_level > 255 || params_.core_level_retry < 1 ||
      params_.core_level_retry > params_.core_level) {
    throw std::invalid_argument("LedDetector: need 1 <= core_level_retry <= core_level <= 255");
  }
  if (!(params_.led_square_side_m > 0.0) || !(params_.track_window_scale >= 1.0)) {
    throw std::invalid_argument("LedDetector: need led_square_side_m > 0 and track_window_scale >= 1");
  }
  const std::size_t pixels =
      static_cast<std::size_t>(camera_.width) * static_cast<std::size_t>(camera_.height);
  visited_.assign(pixels, 0);
  stack_.resize(pixels);
  blobs_.reserve(kMaxBlobs);
  cands_.reserve(kMaxBlobs);
  norm_.reserve(kMaxBlobs);
  edge_.reserve(kMaxEdgePoints);
  centroids_.reserve(1024);
  merged_.reserve(1024);
  merged_count_.reserve(1024);
}

LedDetection LedDetector::detect(const cv::Mat& bgr) {
  LedDetection bad;
  bad.reason = DetectReason::kBadImage;
  if (bgr.empty() || bgr.type() != CV_8UC3 || bgr.cols != camera_.width || bgr.rows != camera_.height) {
    have_track_ = false;
    return bad;
  }
  if (params_.mode == DetectorMode::kPaper) return detect_paper(bgr);

  const cv::Rect full(0, 0, bgr.cols, bgr.rows);
  if (params_.tracking && have_track_) {
    Eigen::Vector2d lo = last_[0], hi = last_[0];
    for (const auto& p : last_) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const Eigen::Vector2d c = 0.5 * (lo + hi);
    const double half =
        std::max(0.5 * params_.track_window_min_px, 0.5 * params_.track_window_scale * (hi - lo).maxCoeff());
    const cv::Rect win = cv::Rect(static_cast<int>(c.x() - half), static_cast<int>(c.y() - half),
                                  static_cast<int>(2 * half) + 1, static_cast<int>(2 * half) + 1) &
                         full;
    if (win.area() > 0) {
      LedDetection t = detect_fast(bgr, win, params_.core_level);
      if (t.found) {
        t.tracked = true;
        last_ = t.points;
        return t;
      }
    }
  }
  LedDetection r = detect_fast(bgr, full, params_.core_level);
  if (!r.found && r.reason == DetectReason::kFewerThanFour && params_.core_level_retry < params_.core_level) {
    r = detect_fast(bgr, full, params_.core_level_retry);
  }
  have_track_ = r.found;
  if (r.found) last_ = r.points;
  return r;
}

LedDetection LedDetector::detect_fast(const cv::Mat& bgr, const cv::Rect& window, int level) {
  find_blobs(bgr, window, level);
  cands_.clear();
  for (const Blob& b : blobs_) {
    LedCandidate c;
    if (make_candidate(bgr, b, c)) cands_.push_back(c);
  }
  // Strongest halos first; the square search looks at the first kMaxCandidates.
  std::sort(cands_.begin(), cands_.end(),
            [](const LedCandidate& a, const LedCandidate& b) { return a.halo > b.halo; });
  if (cands_.size() > kMaxCandidates) cands_.resize(kMaxCandidates);
  LedDetection r = choose_square();
  if (!r.found && params_.recover_fourth &&
      (r.reason == DetectReason::kFewerThanFour || r.reason == DetectReason::kNotASquare)) {
    LedDetection c = complete_square(bgr, window, level);
    if (c.found) return c;
  }
  return r;
}

LedDetection LedDetector::complete_square(const cv::Mat& bgr, const cv::Rect& window, int level) {
  LedDetection res;
  const int n = static_cast<int>(cands_.size());
  res.candidates = n;
  res.reason = n < 4 ? DetectReason::kFewerThanFour : DetectReason::kNotASquare;
  if (n < 3) return res;
  norm_.clear();
  for (const auto& c : cands_) norm_.push_back(camera_.normalize(c.px));
  const double s = params_.led_square_side_m;
  double best = 1e9;
  std::array<Eigen::Vector2d, 4> best_px{};
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (cands_[j].colour != cands_[i].colour) continue;
      for (int k = j + 1; k < n; ++k) {
        if (cands_[k].colour != cands_[i].colour) continue;
        const std::array<int, 3> id{i, j, k};
        double rmin = 1e9, rmax = 0, rsum = 0;
        for (int t : id) {
          rmin = std::min(rmin, cands_[t].radius_px);
          rmax = std::max(rmax, cands_[t].radius_px);
          rsum += cands_[t].radius_px;
        }
        if (rmax > params_.max_size_ratio * rmin + 1.0) continue;
        const double rmean = rsum / 3.0;
        for (int corner = 0; corner < 3; ++corner) {
          // The corner between the other two: the fourth is the parallelogram's opposite vertex
          // (affine prediction; perspective moves it a few pixels, hence the search radius).
          const int b = id[static_cast<std::size_t>(corner)];
          const int a = id[static_cast<std::size_t>((corner + 1) % 3)];
          const int c = id[static_cast<std::size_t>((corner + 2) % 3)];
          std::array<Eigen::Vector3d, 4> d_cam;
          const int nd = fourth_corners(norm_[a], norm_[b], norm_[c], s, d_cam);
          for (int h = 0; h < nd; ++h) {
            Eigen::Vector2d guess;
            if (!camera_.project(d_cam[static_cast<std::size_t>(h)], guess)) continue;
            if (guess.x() < window.x || guess.y() < window.y || guess.x() >= window.x + window.width ||
                guess.y() >= window.y + window.height) {
              continue;
            }
            bool near_candidate = false;
            for (const auto& cd : cands_)
              near_candidate = near_candidate || (cd.px - guess).norm() < 2.0 * rmean + 2.0;
            if (near_candidate) continue;  // the ordinary square search judged that quadruple
            const double side_px =
                0.5 * ((cands_[a].px - cands_[b].px).norm() + (cands_[c].px - cands_[b].px).norm());
            LedCandidate fourth;
            if (!peel_led(bgr, window, level, guess, std::max(4.0, 0.08 * side_px), rmean, cands_[i].colour,
                          fourth)) {
              continue;
            }
            std::array<Eigen::Vector2d, 4> q{norm_[a], norm_[b], norm_[c], camera_.normalize(fourth.px)};
            if (!detail::order_square(q)) continue;
            const detail::SquareFit f = detail::fit_square(q, s);
            if (f.error > params_.recover_square_tolerance || f.distance < params_.min_distance_m ||
                f.distance > params_.max_distance_m || f.tilt > params_.max_tilt_rad || f.error >= best) {
              continue;
            }
            best = f.error;
            best_px = {cands_[a].px, cands_[b].px, cands_[c].px, fourth.px};
          }
        }
      }
    }
  }
  if (best > params_.recover_square_tolerance) return res;
  detail::order_square(best_px);
  res.points = best_px;
  res.found = true;
  res.recovered = true;
  res.reason = DetectReason::kFound;
  res.square_error = best;
  return res;
}

bool LedDetector::peel_led(const cv::Mat& bgr, const cv::Rect& window, int level,
                           const Eigen::Vector2d& guess, double search_px, double radius_px, int colour,
                           LedCandidate& out) {
  // The core's edge where it borders its own coloured halo (not the glare): saturated pixel,
  // unsaturated neighbour, and the halo's chroma a little farther out. Those edge points lie on
  // the core's circle; the glare's own boundary has no chroma (white) and is left out.
  const int half = static_cast<int>(std::ceil(search_px + 1.6 * radius_px + 3.0));
  const int pad = 7;  // the halo samples reach 6 px past the box
  const int gu = static_cast<int>(std::lround(guess.x())), gv = static_cast<int>(std::lround(guess.y()));
  const int u0 = std::max({pad, window.x, gu - half});
  const int u1 = std::min({bgr.cols - 1 - pad, window.x + window.width - 1, gu + half});
  const int v0 = std::max({pad, window.y, gv - half});
  const int v1 = std::min({bgr.rows - 1 - pad, window.y + window.height - 1, gv + half});
  if (u0 > u1 || v0 > v1) return false;
  const double thr = params_.halo_min_excess;
  static constexpr int kDu[4] = {1, -1, 0, 0}, kDv[4] = {0, 0, 1, -1};
  edge_.clear();
  double chroma_sum = 0.0;
  for (int v = v0; v <= v1; ++v) {
    const std::uint8_t* row = bgr.ptr<std::uint8_t>(v);
    for (int u = u0; u <= u1; ++u) {
      const int m = min3(row + 3 * u);
      if (m < level) continue;
      for (int d = 0; d < 4; ++d) {
        const std::uint8_t* q = bgr.ptr<std::uint8_t>(v + kDv[d]) + 3 * (u + kDu[d]);
        const int mq = min3(q);
        if (mq >= level) continue;
        // Glare near the core whitens the halo's inner part: look 2 to 6 px out for its colour.
        int ch = -255;
        for (int k = 2; k <= 6; ++k) {
          ch = std::max(ch, chroma(bgr.ptr<std::uint8_t>(v + k * kDv[d]) + 3 * (u + k * kDu[d]), colour));
        }
        if (ch < 0.67 * thr) continue;
        if (edge_.size() >= kMaxEdgePoints) return false;
        const double t = static_cast<double>(m - level) / std::max(1, m - mq);  // level crossing
        edge_.emplace_back(u + t * kDu[d], v + t * kDv[d]);
        chroma_sum += ch;
      }
    }
  }
  if (edge_.size() < 6) return false;
  const std::size_t n_edge = edge_.size();
  // Hough vote for the centre of a circle of the other LEDs' radius through the edge points
  // (the glare's boundary, where the halo overlaps it, votes elsewhere), then a free fit to the
  // points near the winning circle.
  constexpr int kAcc = 48;
  std::array<float, kAcc * kAcc> acc{};
  const int ah = std::min(kAcc / 2 - 1, static_cast<int>(std::ceil(search_px)) + 1);
  const int ag0u = gu - ah, ag0v = gv - ah, an = 2 * ah + 1;
  for (const auto& p : edge_) {
    for (int k = 0; k < 32; ++k) {
      const double a = 2.0 * M_PI * k / 32.0;
      const int au = static_cast<int>(std::lround(p.x() + radius_px * std::cos(a))) - ag0u;
      const int av = static_cast<int>(std::lround(p.y() + radius_px * std::sin(a))) - ag0v;
      if (au < 0 || av < 0 || au >= an || av >= an) continue;
      acc[static_cast<std::size_t>(av * kAcc + au)] += 1.0f;
    }
  }
  int best_i = -1;
  float best_v = 0.0f;
  for (int av = 0; av < an; ++av) {
    for (int au = 0; au < an; ++au) {
      // 3x3 box sum: the vote of a slightly wrong radius spreads over neighbours.
      float v = 0.0f;
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const int qu = au + du, qv = av + dv;
          if (qu >= 0 && qv >= 0 && qu < an && qv < an) v += acc[static_cast<std::size_t>(qv * kAcc + qu)];
        }
      }
      if (v > best_v) {
        best_v = v;
        best_i = av * kAcc + au;
      }
    }
  }
  if (best_i < 0) return false;
  Eigen::Vector2d c(ag0u + best_i % kAcc, ag0v + best_i / kAcc);
  double r = radius_px;
  const double keep = std::max(1.5, 0.2 * r);
  std::size_t w = 0;
  for (std::size_t i = 0; i < edge_.size(); ++i) {
    if (std::abs((edge_[i] - c).norm() - r) <= keep) edge_[w++] = edge_[i];
  }
  edge_.resize(w);  // shrinks: no allocation
  // The visible arc is often short: fit the centre with the radius held at the other LEDs'
  // (Gauss-Newton on the geometric distance), trim once more and refit.
  for (int pass = 0; pass < 2; ++pass) {
    if (edge_.size() < 6) return false;
    for (int it = 0; it < 10; ++it) {
      Eigen::Matrix2d JtJ = Eigen::Matrix2d::Zero();
      Eigen::Vector2d Jte = Eigen::Vector2d::Zero();
      for (const auto& p : edge_) {
        const Eigen::Vector2d d = c - p;
        const double len = d.norm();
        if (len < 1e-9) continue;
        const Eigen::Vector2d j = d / len;
        JtJ += j * j.transpose();
        Jte += j * (len - r);
      }
      const Eigen::Vector2d step = JtJ.ldlt().solve(Jte);
      if (!step.allFinite()) return false;
      c -= step;
      if (step.norm() < 1e-4) break;
    }
    if (pass == 0) {
      const double tight = std::max(1.0, 0.15 * r);
      w = 0;
      for (std::size_t i = 0; i < edge_.size(); ++i) {
        if (std::abs((edge_[i] - c).norm() - r) <= tight) edge_[w++] = edge_[i];
      }
      edge_.resize(w);
    }
  }
  if ((c - guess).norm() > search_px + 1.0) return false;
  double ss = 0.0;
  std::array<bool, 12> sector{};
  for (const auto& p : edge_) {
    const Eigen::Vector2d d = p - c;
    const double e = d.norm() - r;
    ss += e * e;
    const double a = std::atan2(d.y(), d.x()) + M_PI;
    sector[static_cast<std::size_t>(std::min(11, static_cast<int>(a / (2.0 * M_PI) * 12.0)))] = true;
  }
  if (std::sqrt(ss / static_cast<double>(edge_.size())) > 0.35 + 0.03 * r) return false;
  if (chroma_sum / static_cast<double>(n_edge) < thr) return false;  // a faint tint is not a halo
  // At least a third of the circle seen (four 30-degree sectors), so the centre is fixed.
  int seen = 0;
  for (bool b : sector) seen += b ? 1 : 0;
  if (seen < 4) return false;
  const int cu = static_cast<int>(std::lround(c.x())), cv = static_cast<int>(std::lround(c.y()));
  if (cu < 0 || cv < 0 || cu >= bgr.cols || cv >= bgr.rows ||
      min3(bgr.ptr<std::uint8_t>(cv) + 3 * cu) < level) {
    return false;
  }
  out.px = c;
  out.radius_px = r;
  out.colour = colour;
  out.halo = chroma_sum / static_cast<double>(edge_.size());
  return true;
}

void LedDetector::find_blobs(const cv::Mat& bgr, const cv::Rect& w, int level) {
  const int W = camera_.width;
  for (int v = w.y; v < w.y + w.height; ++v) {
    std::memset(visited_.data() + static_cast<std::size_t>(v) * W + w.x, 0,
                static_cast<std::size_t>(w.width));
  }
  blobs_.clear();
  const auto lv = static_cast<std::uint8_t>(level);
  const double max_area = 2.0 * M_PI * params_.led_radius_max_px * params_.led_radius_max_px;
  // A stride of 2 in both directions meets every core of radius >= 1.5 px (the lattice's
  // covering radius is sqrt(2)); the fill then runs at full resolution.
  for (int v = w.y; v < w.y + w.height; v += 2) {
    const std::uint8_t* row = bgr.ptr<std::uint8_t>(v);
    for (int u = w.x; u < w.x + w.width; u += 2) {
      const std::uint8_t* p = row + 3 * u;
      if (p[1] < lv || p[2] < lv || p[0] < lv) continue;
      const int seed = v * W + u;
      if (visited_[static_cast<std::size_t>(seed)]) continue;
      Blob b;
      b.u0 = b.u1 = u;
      b.v0 = b.v1 = v;
      int top = 0;
      stack_[static_cast<std::size_t>(top++)] = seed;
      visited_[static_cast<std::size_t>(seed)] = 1;
      while (top > 0) {
        const int idx = stack_[static_cast<std::size_t>(--top)];
        const int pu = idx % W, pv = idx / W;
        ++b.n;
        if (b.n <= max_area) {
          b.su += pu;
          b.sv += pv;
          b.suu += static_cast<double>(pu) * pu;
          b.svv += static_cast<double>(pv) * pv;
          b.suv += static_cast<double>(pu) * pv;
          b.u0 = std::min(b.u0, pu);
          b.u1 = std::max(b.u1, pu);
          b.v0 = std::min(b.v0, pv);
          b.v1 = std::max(b.v1, pv);
        }
        for (int dv = -1; dv <= 1; ++dv) {
          const int qv = pv + dv;
          if (qv < w.y || qv >= w.y + w.height) continue;
          const std::uint8_t* qrow = bgr.ptr<std::uint8_t>(qv);
          for (int du = -1; du <= 1; ++du) {
            const int qu = pu + du;
            if ((du == 0 && dv == 0) || qu < w.x || qu >= w.x + w.width) continue;
            const int q = qv * W + qu;
            if (visited_[static_cast<std::size_t>(q)]) continue;
            const std::uint8_t* qp = qrow + 3 * qu;
            if (qp[0] < lv || qp[1] < lv || qp[2] < lv) continue;
            visited_[static_cast<std::size_t>(q)] = 1;
            stack_[static_cast<std::size_t>(top++)] = q;
          }
        }
      }
      if (blobs_.size() < kMaxBlobs) blobs_.push_back(b);
    }
  }
}

bool LedDetector::make_candidate(const cv::Mat& bgr, const Blob& b, LedCandidate& out) const {
  const double max_area = M_PI * params_.led_radius_max_px * params_.led_radius_max_px;
  if (b.n < 2 || b.n > max_area) return false;
  const double r = std::sqrt(b.n / M_PI);
  const int bw = b.u1 - b.u0 + 1, bh = b.v1 - b.v0 + 1;
  if (static_cast<double>(b.n) / (bw * bh) < 0.35) return false;
  if (b.n >= 9) {  // compactness: reflections are streaks
    const double mu = b.su / b.n, mv = b.sv / b.n;
    const double cuu = b.suu / b.n - mu * mu, cvv = b.svv / b.n - mv * mv, cuv = b.suv / b.n - mu * mv;
    const double tr = cuu + cvv, dt = cuu * cvv - cuv * cuv;
    const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - dt));
    const double l1 = 0.5 * tr + disc, l2 = std::max(1e-9, 0.5 * tr - disc);
    if (std::sqrt(l1 / l2) > params_.max_elongation) return false;
  }
  const int W = bgr.cols, H = bgr.rows;
  // Sub-pixel centroid: brightness above the local floor, over the core and its fringe.
  const int u0 = std::max(0, b.u0 - 2), u1 = std::min(W - 1, b.u1 + 2);
  const int v0 = std::max(0, b.v0 - 2), v1 = std::min(H - 1, b.v1 + 2);
  double border = 0.0;
  int nb = 0;
  for (int u = u0; u <= u1; ++u) {
    border += min3(bgr.ptr<std::uint8_t>(v0) + 3 * u) + min3(bgr.ptr<std::uint8_t>(v1) + 3 * u);
    nb += 2;
  }
  for (int v = v0 + 1; v < v1; ++v) {
    border += min3(bgr.ptr<std::uint8_t>(v) + 3 * u0) + min3(bgr.ptr<std::uint8_t>(v) + 3 * u1);
    nb += 2;
  }
  border /= std::max(1, nb);
  const double floor = border + 0.3 * (255.0 - border);
  double sw = 0, swu = 0, swv = 0;
  for (int v = v0; v <= v1; ++v) {
    const std::uint8_t* row = bgr.ptr<std::uint8_t>(v);
    for (int u = u0; u <= u1; ++u) {
      const double wgt = min3(row + 3 * u) - floor;
      if (wgt <= 0.0) continue;
      sw += wgt;
      swu += wgt * u;
      swv += wgt * v;
    }
  }
  if (sw <= 0.0) return false;
  out.px = Eigen::Vector2d(swu / sw, swv / sw);
  out.radius_px = r;

  // Halo: mean colour on rings just outside the core against a ring farther out.
  static const auto kRing = [] {
    std::array<std::array<double, 2>, kRingSamples> t{};
    for (int i = 0; i < kRingSamples; ++i)
      t[i] = {std::cos(2 * M_PI * i / kRingSamples), std::sin(2 * M_PI * i / kRingSamples)};
    return t;
  }();
  // dark_half: the mean of the darker half of the samples, so a bright neighbour (a lamp's
  // glare on one side) does not lift the local background.
  auto ring_mean = [&](double radius, std::array<double, 3>& m, bool dark_half) {
    std::array<std::array<int, 3>, kRingSamples> px{};
    std::array<int, kRingSamples> sum{};
    for (int i = 0; i < kRingSamples; ++i) {
      const auto& cs = kRing[static_cast<std::size_t>(i)];
      const int u = std::clamp(static_cast<int>(std::lround(out.px.x() + radius * cs[0])), 0, W - 1);
      const int v = std::clamp(static_cast<int>(std::lround(out.px.y() + radius * cs[1])), 0, H - 1);
      const std::uint8_t* p = bgr.ptr<std::uint8_t>(v) + 3 * u;
      px[static_cast<std::size_t>(i)] = {p[0], p[1], p[2]};
      sum[static_cast<std::size_t>(i)] = p[0] + p[1] + p[2];
    }
    m = {0, 0, 0};
    int used = 0;
    if (dark_half) {
      std::array<int, kRingSamples> sorted = sum;
      std::nth_element(sorted.begin(), sorted.begin() + kRingSamples / 2, sorted.end());
      const int median = sorted[kRingSamples / 2];
      for (int i = 0; i < kRingSamples; ++i) {
        if (sum[static_cast<std::size_t>(i)] > median) continue;
        for (int c = 0; c < 3; ++c)
          m[static_cast<std::size_t>(c)] += px[static_cast<std::size_t>(i)][static_cast<std::size_t>(c)];
        ++used;
      }
    } else {
      for (int i = 0; i < kRingSamples; ++i) {
        for (int c = 0; c < 3; ++c)
          m[static_cast<std::size_t>(c)] += px[static_cast<std::size_t>(i)][static_cast<std::size_t>(c)];
      }
      used = kRingSamples;
    }
    for (double& x : m) x /= std::max(1, used);
  };
  std::array<double, 3> h1, h2, bg;
  ring_mean(r + 1.5, h1, false);
  ring_mean(r + 3.0, h2, false);
  ring_mean(2.5 * r + 9.0, bg, true);
  std::array<double, 3> e;
  for (int c = 0; c < 3; ++c) e[c] = 0.5 * (h1[c] + h2[c]) - bg[c];
  const double eb = e[0], eg = e[1], er = e[2];
  // The halo's colour is judged on the excess over the local background, by its chroma (white
  // glare from a nearby lamp adds to every channel and cancels) and by dominance (amber and
  // other broad-spectrum lamps are rejected).
  out.colour = 0;
  const double red_chroma = er - std::max(eb, eg), green_chroma = eg - std::max(eb, er);
  if (red_chroma >= params_.halo_min_excess && er >= params_.halo_dominance * std::max({eb, eg, 1.0})) {
    out.colour = 1;
    out.halo = red_chroma;
  } else if (green_chroma >= params_.halo_min_excess &&
             eg >= params_.halo_dominance * std::max({eb, er, 1.0})) {
    out.colour = 2;
    out.halo = green_chroma;
  }
  return out.colour != 0;
}

LedDetection LedDetector::choose_square() {
  LedDetection res;
  const int n = static_cast<int>(cands_.size());
  res.candidates = n;
  if (n < 4) {
    res.reason = DetectReason::kFewerThanFour;
    return res;
  }
  norm_.clear();
  for (const auto& c : cands_) norm_.push_back(camera_.normalize(c.px));
  struct Quad {
    std::array<int, 4> idx;
    double score;
  };
  std::array<Quad, kMaxValidQuads> valid;
  std::size_t nvalid = 0;
  int best = -1;
  const double s = params_.led_square_side_m;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (cands_[j].colour != cands_[i].colour) continue;
      for (int k = j + 1; k < n; ++k) {
        if (cands_[k].colour != cands_[i].colour) continue;
        for (int l = k + 1; l < n; ++l) {
          if (cands_[l].colour != cands_[i].colour) continue;
          const std::array<int, 4> id{i, j, k, l};
          double rmin = 1e9, rmax = 0;
          for (int t : id) {
            rmin = std::min(rmin, cands_[t].radius_px);
            rmax = std::max(rmax, cands_[t].radius_px);
          }
          // Quantisation makes tiny cores' radii noisy: allow one pixel of slack.
          if (rmax > params_.max_size_ratio * rmin + 1.0) continue;
          std::array<Eigen::Vector2d, 4> q{norm_[i], norm_[j], norm_[k], norm_[l]};
          if (!detail::order_square(q)) continue;
          const detail::SquareFit f = detail::fit_square(q, s);
          if (f.error > params_.square_tolerance || f.distance < params_.min_distance_m ||
              f.distance > params_.max_distance_m || f.tilt > params_.max_tilt_rad) {
            continue;
          }
          const double score = f.error + 0.05 * std::log(rmax / rmin);
          if (nvalid < kMaxValidQuads) {
            valid[nvalid] = Quad{id, score};
            if (best < 0 || score < valid[static_cast<std::size_t>(best)].score)
              best = static_cast<int>(nvalid);
            ++nvalid;
          }
        }
      }
    }
  }
  if (best < 0) {
    res.reason = DetectReason::kNotASquare;
    return res;
  }
  const Quad& b = valid[static_cast<std::size_t>(best)];
  for (std::size_t v = 0; v < nvalid; ++v) {
    bool disjoint = true;
    for (int a : valid[v].idx) {
      for (int c : b.idx) disjoint = disjoint && a != c;
    }
    if (disjoint) {
      res.reason = DetectReason::kAmbiguous;
      return res;
    }
  }
  std::array<Eigen::Vector2d, 4> px{cands_[b.idx[0]].px, cands_[b.idx[1]].px, cands_[b.idx[2]].px,
                                    cands_[b.idx[3]].px};
  detail::order_square(px);
  res.points = px;
  res.found = true;
  res.reason = DetectReason::kFound;
  res.square_error = b.score;
  return res;
}

}  // namespace vision
