#include "vision/led_detector.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "square_fit.hpp"

namespace vision {

namespace {

constexpr std::size_t kMaxBlobs = 512;
constexpr int kRingSamples = 16;
constexpr std::size_t kMaxValidQuads = 64;
constexpr std::size_t kMaxEdgePoints = 2048;
constexpr int kEvidenceRays = 32;                     ///< rays cast from a core's centre to find its edge
constexpr int kMinSupport = (kEvidenceRays + 2) / 3;  ///< a third of the rays, rounded up
/// An open place explains the three cores' sizes much worse than a confirmed one when its
/// size_misfit is twice the confirmed one's and this much more (2 % in radius).
constexpr double kSizeMargin = 0.02;
constexpr int kMinHeadroom = 25;  ///< a core's edge: this many levels below saturation, a drop as large

constexpr int kWhite = 7;                 ///< the colour mask of a white halo (every channel)
constexpr double kWhiteSaturation = 0.3;  ///< a halo's excess below this HSV saturation is white
/// [deg] the LEDs of one valve share their halo's hue within this: their measured hues spread over 15 deg.
constexpr double kHueTolerance = 30.0;
constexpr std::size_t kMaxPerColour = 24;  ///< candidates of one colour the square search looks at
/// ... and of all colours: same_colour() compares hues, not colour classes, so candidates of
/// neighbouring classes form quadruples together, and the search is O(n^4) (fuzz_led_detector:
/// a frame tiled with LED-like blobs gave 100+ candidates and one detect() ran for minutes).
constexpr std::size_t kMaxSquareCandidates = 24;

constexpr int kDarkRun = 16;
constexpr int kFloorStride = 16;  ///< frame_floor()'s grid [px]  ///< pixels the seed scan tests at once for
                                  ///< a byte at the level (a power of 2)

/// The largest of n bytes: a max reduction the compiler vectorizes.
inline std::uint8_t max_byte(const std::uint8_t* p, int n) {
  std::uint8_t m = 0;
  for (int i = 0; i < n; ++i) m = std::max(m, p[i]);
  return m;
}

inline int min3(const std::uint8_t* p) {
  return std::min(p[0], std::min(p[1], p[2]));
}

/// The halo's chroma of a pixel for an LED colour (a mask of its channels, bit 0 blue, 1 green,
/// 2 red): its weakest channel above the strongest other one. White (all three) has no chroma to
/// show: large, so that a check of it passes.
inline int chroma(const std::uint8_t* p, int colour) {
  if (colour == kWhite) return 255;
  int in = 255, out = 0;
  for (int c = 0; c < 3; ++c) {
    if (colour & (1 << c))
      in = std::min<int>(in, p[c]);
    else
      out = std::max<int>(out, p[c]);
  }
  return in - out;
}

/// Whether two candidates' halos are of one colour: both white, or hues within kHueTolerance.
inline bool same_colour(const LedCandidate& a, const LedCandidate& b) {
  if ((a.colour == kWhite) != (b.colour == kWhite)) return false;
  if (a.colour == kWhite) return true;
  const double d = std::abs(a.hue - b.hue);
  return std::min(d, 360.0 - d) <= kHueTolerance;
}

/// Candidates for the fourth corner (camera frame) of a square of side s whose corners a, b, c
/// (b between the other two) are seen at normalized points: depths by Newton's method on
/// |AB| = |CB| = s and AB . CB = 0 from several starts around the weak-perspective depth, since
/// three points of a plane have more than one such solution (the P3P ambiguity). Returns how
/// many distinct ones were written to d_cam (z3: the depths of a, b, c in each).
int fourth_corners(const Eigen::Vector2d& na, const Eigen::Vector2d& nb, const Eigen::Vector2d& nc, double s,
                   std::array<Eigen::Vector3d, 4>& d_cam, std::array<Eigen::Vector3d, 4>& z3) {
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
    if (!seen && count < 4) {
      z3[static_cast<std::size_t>(count)] = Eigen::Vector3d(A.z(), B.z(), C.z());
      d_cam[static_cast<std::size_t>(count++)] = d;
    }
  }
  return count;
}

/// How badly one pose explains three cores' image radii r (ordered as the corners a, b, c) from
/// its depths z: the RMS about their mean of log(r z), since a core's radius goes as 1 / depth.
double size_misfit(const std::array<double, 3>& r, const Eigen::Vector3d& z) {
  std::array<double, 3> l{};
  for (std::size_t k = 0; k < 3; ++k) l[k] = std::log(std::max(1e-3, r[k]) * z(static_cast<Eigen::Index>(k)));
  const double m = (l[0] + l[1] + l[2]) / 3.0;
  return std::sqrt(((l[0] - m) * (l[0] - m) + (l[1] - m) * (l[1] - m) + (l[2] - m) * (l[2] - m)) / 3.0);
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
  if (params_.paper_blur_kernel_px < 0 ||
      (params_.paper_blur_kernel_px > 0 &&
       (params_.paper_blur_kernel_px % 2 == 0 || !(params_.paper_blur_sigma_px > 0.0)))) {
    throw std::invalid_argument(
        "LedDetector: need paper_blur_kernel_px 0 or odd, with paper_blur_sigma_px > 0");
  }
  if (!(params_.square_reprojection_sigmas >= 0.0) || !(params_.centroid_sigma_px > 0.0) ||
      !(params_.led_placement_sigma_m >= 0.0)) {
    throw std::invalid_argument(
        "LedDetector: need square_reprojection_sigmas >= 0, centroid_sigma_px > 0, led_placement_sigma_m >= "
        "0");
  }
  const std::size_t pixels =
      static_cast<std::size_t>(camera_.width) * static_cast<std::size_t>(camera_.height);
  visited_.assign(pixels, 0);
  stack_.resize(pixels);
  blobs_.reserve(kMaxBlobs);
  cands_.reserve(kMaxBlobs);
  floor_samples_.reserve(
      static_cast<std::size_t>((camera_.width / kFloorStride + 1) * (camera_.height / kFloorStride + 1)));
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
  // A bright veil (haze, a lit fog) above a pass's level is no core, but the fill would flood it
  // whole: each pass's level stays core_above_floor above the frame's median.
  const int floor = frame_floor(bgr);
  const int first = std::max(params_.core_level, std::min(255, floor + params_.core_above_floor));
  LedDetection r = detect_fast(bgr, full, first);
  const int retry = std::max(params_.core_level_retry, std::min(255, floor + params_.core_above_floor));
  // Haze and blur leave some cores below the first level: a frame with fewer than four, or with
  // no square among those it found, is searched again lower.
  if (!r.found && (r.reason == DetectReason::kFewerThanFour || r.reason == DetectReason::kNotASquare) &&
      retry < first) {
    r = detect_fast(bgr, full, retry);
  }
  have_track_ = r.found;
  if (r.found) last_ = r.points;
  return r;
}

int LedDetector::frame_floor(const cv::Mat& bgr) {
  // The median of min(B,G,R) on a sparse grid: what most of the frame is (a veil, a wall).
  floor_samples_.clear();
  for (int v = kFloorStride / 2; v < bgr.rows; v += kFloorStride) {
    const std::uint8_t* row = bgr.ptr<std::uint8_t>(v);
    for (int u = kFloorStride / 2; u < bgr.cols; u += kFloorStride)
      floor_samples_.push_back(min3(row + 3 * u));
  }
  if (floor_samples_.empty()) return 0;
  const auto mid = floor_samples_.begin() + static_cast<long>(floor_samples_.size() / 2);
  std::nth_element(floor_samples_.begin(), mid, floor_samples_.end());
  return *mid;
}

LedDetection LedDetector::detect_fast(const cv::Mat& bgr, const cv::Rect& window, int level) {
  find_blobs(bgr, window, level);
  cands_.clear();
  for (const Blob& b : blobs_) {
    LedCandidate c;
    if (make_candidate(bgr, b, c)) cands_.push_back(c);
  }
  // Strongest halos first; the square search looks at the first kMaxPerColour of each colour
  // (lamps of another colour do not crowd out the LEDs).
  std::sort(cands_.begin(), cands_.end(),
            [](const LedCandidate& a, const LedCandidate& b) { return a.halo > b.halo; });
  {
    std::array<std::size_t, 8> per{};
    std::size_t w = 0;
    for (std::size_t i = 0; i < cands_.size(); ++i) {
      if (per[static_cast<std::size_t>(cands_[i].colour)]++ < kMaxPerColour) cands_[w++] = cands_[i];
    }
    cands_.resize(std::min(w, kMaxSquareCandidates));  // shrinks: no allocation
  }
  LedDetection r = choose_square();
  // The haze pass's lower level blurs a core's edge into a glare's: no recovery there.
  const bool recover = params_.recover_fourth && level >= params_.core_level;
  if (r.found) {
    // A core merged with glare on one side passes as a blob but its centroid is pulled toward
    // the glare: drop such a candidate and recover its LED from the other three.
    // A glare merged all round makes the core too large for its depth instead.
    std::array<Eigen::Vector2d, 4> q;
    for (int i = 0; i < 4; ++i)
      q[static_cast<std::size_t>(i)] = camera_.normalize(r.points[static_cast<std::size_t>(i)]);
    // The corners' depths from the best square pose (q keeps the points' order): the exact
    // homography's are off for a small square.
    const detail::SquarePose pose = detail::pose_square(q, params_.led_square_side_m);
    const std::array<double, 4> depth =
        pose.rms < 1.0 ? pose.depth : detail::fit_square(q, params_.led_square_side_m).depth;
    std::array<int, 4> idx{-1, -1, -1, -1};
    std::array<double, 4> rad{}, size{};
    for (std::size_t k = 0; k < 4; ++k) {
      for (std::size_t i = 0; i < cands_.size(); ++i) {
        if (cands_[i].px == r.points[k]) idx[k] = static_cast<int>(i);
      }
      const LedCandidate& cd = cands_[static_cast<std::size_t>(idx[k])];
      // At the blob level: blur and noise leave small cores' peaks below the edge level.
      rad[k] = core_radius_at(bgr, cd.px, level, cd.radius_px);
      size[k] = rad[k] * depth[k];
    }
    std::array<double, 4> sorted = size;
    std::sort(sorted.begin(), sorted.end());
    const double ref = 0.5 * (sorted[1] + sorted[2]);
    int dirty = -1, n_dirty = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const bool sized = std::abs(size[k] - ref) <= 0.25 * ref + 0.75 * depth[k];
      const LedCandidate& cd = cands_[static_cast<std::size_t>(idx[k])];
      if (sized && core_evidence(bgr, cd.px, rad[k], level, false).contra <= 1) continue;
      dirty = idx[k];
      ++n_dirty;
    }
    if (n_dirty == 0) return r;
    r = LedDetection{};
    r.candidates = static_cast<int>(cands_.size());
    r.reason = DetectReason::kNotASquare;
    if (n_dirty > 1 || !recover) return r;
    cands_.erase(cands_.begin() + dirty);  // no allocation
    LedDetection c = complete_square(bgr, window, level);
    c.candidates = r.candidates;
    return c.found ? c : r;
  }
  if (recover && (r.reason == DetectReason::kFewerThanFour || r.reason == DetectReason::kNotASquare)) {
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
  int accepted = 0;
  std::array<Eigen::Vector2d, 4> best_px;
  best_px.fill(Eigen::Vector2d::Zero());
  double best_err = 1e9;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (!same_colour(cands_[i], cands_[j])) continue;
      for (int k = j + 1; k < n; ++k) {
        if (!same_colour(cands_[i], cands_[k]) || !same_colour(cands_[j], cands_[k])) continue;
        const std::array<int, 3> id{i, j, k};
        double rmin = 1e9, rmax = 0;
        for (int t : id) {
          rmin = std::min(rmin, cands_[t].radius_px);
          rmax = std::max(rmax, cands_[t].radius_px);
        }
        if (rmax > params_.max_size_ratio * rmin + 1.0) continue;
        // The three must be clean LED cores themselves (no glare bias), and their core radius
        // predicts the fourth's.
        std::array<double, 3> rc{};
        bool clean = true;
        for (int t = 0; t < 3 && clean; ++t) {
          const LedCandidate& cd = cands_[static_cast<std::size_t>(id[static_cast<std::size_t>(t)])];
          rc[static_cast<std::size_t>(t)] = core_radius(bgr, cd.px, level, cd.radius_px);
          clean = core_evidence(bgr, cd.px, rc[static_cast<std::size_t>(t)], level, false).contra <= 1;
        }
        if (!clean) continue;
        const double rmean = (rc[0] + rc[1] + rc[2]) / 3.0;
        // Every place the three put the fourth LED (three choices of the middle corner, up to four
        // P3P solutions each) is either refuted (no saturated disc of the core's size fits there),
        // confirmed (a core's edge) or open (inside glare: an LED may hide there). One confirmed
        // and none open, or the three give no answer: a glare's boundary can mimic a core's arc
        // where the true LED is hidden elsewhere.
        int confirmed = 0, open = 0, support = 0;
        std::array<Eigen::Vector2d, 12> open_px;  // 3 corners x at most 4 solutions
        open_px.fill(Eigen::Vector2d::Zero());
        std::array<double, 12> open_size{};  // size_misfit of each open place's pose
        std::array<Eigen::Vector2d, 4> tri_px;
        tri_px.fill(Eigen::Vector2d::Zero());
        double tri_err = 1e9, tri_size = 0.0, tri_r = 0.0;
        for (int corner = 0; corner < 3; ++corner) {
          // b: the corner between the other two; the fourth is opposite it.
          const int b = id[static_cast<std::size_t>(corner)];
          const int a = id[static_cast<std::size_t>((corner + 1) % 3)];
          const int c = id[static_cast<std::size_t>((corner + 2) % 3)];
          std::array<Eigen::Vector3d, 4> d_cam;
          std::array<Eigen::Vector3d, 4> z3;
          z3.fill(Eigen::Vector3d::Zero());
          const int nd = fourth_corners(norm_[a], norm_[b], norm_[c], s, d_cam, z3);
          for (int h = 0; h < nd; ++h) {
            Eigen::Vector2d guess;
            if (!camera_.project(d_cam[static_cast<std::size_t>(h)], guess)) continue;
            // Nearer LEDs look larger: the fourth's radius from the three's by depth.
            const Eigen::Vector3d& zh = z3[static_cast<std::size_t>(h)];
            const double r4 = rmean * zh.mean() / d_cam[static_cast<std::size_t>(h)].z();
            const double size_err = size_misfit(
                {rc[static_cast<std::size_t>((corner + 1) % 3)], rc[static_cast<std::size_t>(corner)],
                 rc[static_cast<std::size_t>((corner + 2) % 3)]},
                zh);
            if (guess.x() < window.x || guess.y() < window.y || guess.x() >= window.x + window.width ||
                guess.y() >= window.y + window.height) {
              open_size[static_cast<std::size_t>(open)] = size_err;
              open_px[static_cast<std::size_t>(open++)] = guess;  // out of view: cannot be refuted
              continue;
            }
            const double side_px =
                0.5 * ((cands_[a].px - cands_[b].px).norm() + (cands_[c].px - cands_[b].px).norm());
            // Three clean cores predict the fourth's centre to about a pixel; a fit that wanders
            // farther follows a glare's boundary, not the core's edge.
            const double search = std::max(1.0, 0.2 * r4) + 0.01 * side_px;
            if (!core_fits_near(bgr, guess, search, r4, level)) continue;  // refuted
            Eigen::Vector2d fourth;
            bool ok = confirm_core(bgr, level, guess, search, r4, cands_[i].colour, fourth);
            // The four must pass as a square as choose_square's do, on a tighter metric
            // tolerance (a small square by its reprojection).
            double misfit = 1e9;
            if (ok) {
              std::array<Eigen::Vector2d, 4> q{norm_[a], norm_[b], norm_[c], camera_.normalize(fourth)};
              ok = detail::order_square(q) && square_fits(q, params_.recover_square_tolerance, misfit);
            }
            if (!ok) {
              open_size[static_cast<std::size_t>(open)] = size_err;
              open_px[static_cast<std::size_t>(open++)] = guess;
              continue;
            }
            // Two distinct confirmed places: the one with the most support is kept, the other
            // is open (near-identical P3P solutions are one place).
            const bool keep = last_support_ > support || (last_support_ == support && misfit < tri_err);
            if (confirmed > 0 && (fourth - tri_px[3]).norm() > 2.0) {
              open_size[static_cast<std::size_t>(open)] = keep ? tri_size : size_err;
              open_px[static_cast<std::size_t>(open++)] = keep ? tri_px[3] : fourth;
            }
            ++confirmed;
            if (keep) {
              support = last_support_;
              tri_err = misfit;
              tri_size = size_err;
              tri_r = r4;
              tri_px = {cands_[a].px, cands_[b].px, cands_[c].px, fourth};
            }
          }
        }
        if (confirmed == 0) continue;
        // An open place over the confirmed core is the same LED (near-identical P3P solutions).
        // Nor is one whose pose explains the three cores' sizes much worse than the confirmed
        // place's: the P3P solutions differ in the depths they give the three.
        bool conflict = false;
        for (int o = 0; o < open; ++o) {
          conflict =
              conflict ||
              ((open_px[static_cast<std::size_t>(o)] - tri_px[3]).norm() > std::max(1.0, 0.25 * tri_r) &&
               open_size[static_cast<std::size_t>(o)] < std::max(2.0 * tri_size, tri_size + kSizeMargin));
        }
        // Three quarters of a sharp circle of the predicted radius is a core, not a glare boundary.
        if (conflict && support < 3 * kEvidenceRays / 4) continue;
        // Two triples confirming different places: which one is the LED is not known, so neither.
        if (accepted > 0 && (tri_px[3] - best_px[3]).norm() > 2.0) {
          res.reason = DetectReason::kAmbiguous;
          return res;
        }
        ++accepted;
        if (tri_err < best_err) {
          best_err = tri_err;
          best_px = tri_px;
        }
      }
    }
  }
  if (accepted == 0) return res;
  detail::order_square(best_px);
  res.points = best_px;
  res.found = true;
  res.recovered = true;
  res.reason = DetectReason::kFound;
  res.square_error = best_err;
  return res;
}

namespace {

const std::array<Eigen::Vector2d, kEvidenceRays>& evidence_rays() {
  static const auto kRays = [] {
    std::array<Eigen::Vector2d, kEvidenceRays> t{};
    for (int i = 0; i < kEvidenceRays; ++i)
      t[static_cast<std::size_t>(i)] = {std::cos(2 * M_PI * i / kEvidenceRays),
                                        std::sin(2 * M_PI * i / kEvidenceRays)};
    return t;
  }();
  return kRays;
}

/// Where a saturated core's edge is measured: just below saturation, so that the edge shows
/// against a glare brighter than the blob level too (the haze pass keeps its lower level).
inline int edge_level(int level) {
  return level >= 200 ? std::max(level, 255 - kMinHeadroom) : level;
}

/// The darkest channel at p, bilinear between the four nearest pixels (the edge crossings of
/// small cores need better than a pixel), or -1 outside the image.
inline int sample_min3(const cv::Mat& bgr, const Eigen::Vector2d& p) {
  const double fu = std::floor(p.x()), fv = std::floor(p.y());
  const int u = static_cast<int>(fu), v = static_cast<int>(fv);
  if (u < 0 || v < 0 || u + 1 >= bgr.cols || v + 1 >= bgr.rows) return -1;
  const double au = p.x() - fu, av = p.y() - fv;
  const std::uint8_t* r0 = bgr.ptr<std::uint8_t>(v) + 3 * u;
  const std::uint8_t* r1 = bgr.ptr<std::uint8_t>(v + 1) + 3 * u;
  const double m =
      (1 - av) * ((1 - au) * min3(r0) + au * min3(r0 + 3)) + av * ((1 - au) * min3(r1) + au * min3(r1 + 3));
  return static_cast<int>(std::lround(m));
}

/// First distance in [t0, t1] (0.5 px steps) along c + t d where the darkest channel falls below
/// level, interpolated between samples; -1 when it does not (or the ray leaves the image).
double ray_crossing(const cv::Mat& bgr, const Eigen::Vector2d& c, const Eigen::Vector2d& d, double t0,
                    double t1, int level) {
  int prev = sample_min3(bgr, c + t0 * d);
  if (prev < level) return -1.0;
  for (double t = t0 + 0.5; t <= t1; t += 0.5) {
    const int m = sample_min3(bgr, c + t * d);
    if (m < 0) return -1.0;
    // Two samples in a row below the level: one noisy pixel inside a saturated core is not its edge.
    if (m < level && sample_min3(bgr, c + (t + 0.5) * d) < level)
      return t - 0.5 + 0.5 * static_cast<double>(std::max(0, prev - level)) / std::max(1, prev - m);
    prev = m;
  }
  return -1.0;
}

/// A saturated core's edge along c + t d, t in [t0, t1]: where the darkest channel falls half
/// way from saturation to the level 2 px beyond it (the background there, a glare's pedestal
/// included: a fixed level is crossed farther out beside a glare, by up to the blur's width).
/// -1 when the ray does not leave the core. sharp: the fall is a core's edge (kMinHeadroom
/// levels within 3 px, to below 255 - kMinHeadroom), not a glare's gradual boundary.
double edge_along(const cv::Mat& bgr, const Eigen::Vector2d& c, const Eigen::Vector2d& d, double t0,
                  double t1, int level, bool& sharp) {
  sharp = false;
  const double t = ray_crossing(bgr, c, d, t0, t1, edge_level(level));
  if (t < 0.0) return -1.0;
  const int before = sample_min3(bgr, c + std::max(0.0, t - 1.0) * d);
  const int after = sample_min3(bgr, c + (t + 2.0) * d);
  if (after < 0) return t;
  sharp = after <= 255 - kMinHeadroom && before - after >= kMinHeadroom;
  const double half = 0.5 * (255.0 + after);
  if (half >= edge_level(level)) return t;
  double prev = sample_min3(bgr, c + t * d);
  for (double x = t + 0.25; x <= t + 2.0; x += 0.25) {
    const int m = sample_min3(bgr, c + x * d);
    if (m < half) return x - 0.25 + 0.25 * std::max(0.0, prev - half) / std::max(1.0, prev - m);
    prev = m;
  }
  return t;
}

}  // namespace

double LedDetector::core_radius(const cv::Mat& bgr, const Eigen::Vector2d& c, int level,
                                double blob_radius) const {
  // The median edge distance (edge_along, as the recovery measures the fourth core).
  std::array<double, kEvidenceRays / 2> t{};
  int n = 0;
  const auto& rays = evidence_rays();
  for (int i = 0; i < kEvidenceRays; i += 2) {
    bool sharp = false;
    const double x = edge_along(bgr, c, rays[static_cast<std::size_t>(i)], 0.0,
                                params_.led_radius_max_px + 2.0, level, sharp);
    if (x > 0.0) t[static_cast<std::size_t>(n++)] = x;
  }
  if (n < kEvidenceRays / 4) return blob_radius;
  std::nth_element(t.begin(), t.begin() + n / 2, t.begin() + n);
  return t[static_cast<std::size_t>(n / 2)];
}

double LedDetector::core_radius_at(const cv::Mat& bgr, const Eigen::Vector2d& c, int crossing,
                                   double blob_radius) const {
  // The median distance at which the core's level is crossed: a glare merged on one side
  // lengthens only some rays.
  std::array<double, kEvidenceRays / 2> t{};
  int n = 0;
  const auto& rays = evidence_rays();
  for (int i = 0; i < kEvidenceRays; i += 2) {
    const double x = ray_crossing(bgr, c, rays[static_cast<std::size_t>(i)], 0.0,
                                  params_.led_radius_max_px + 2.0, crossing);
    if (x > 0.0) t[static_cast<std::size_t>(n++)] = x;
  }
  if (n < kEvidenceRays / 4) return blob_radius;
  std::nth_element(t.begin(), t.begin() + n / 2, t.begin() + n);
  return t[static_cast<std::size_t>(n / 2)];
}

LedDetector::CoreEvidence LedDetector::core_evidence(const cv::Mat& bgr, const Eigen::Vector2d& c, double r,
                                                     int level, bool collect) {
  // Along each ray: the core must be saturated well inside its radius (else "contra": the
  // centre is off or there is no core), and where the core's edge shows it is a sharp drop
  // near the radius ("support"); a ray still saturated past the radius is in glare (neutral).
  CoreEvidence e;
  if (collect) edge_.clear();
  const double inner = std::max(0.6 * r, r - 1.5);
  const auto& rays = evidence_rays();
  for (int i = 0; i < kEvidenceRays; ++i) {
    const Eigen::Vector2d& d = rays[static_cast<std::size_t>(i)];
    const int in = sample_min3(bgr, c + inner * d);
    if (in < level) {
      ++e.contra;
      continue;
    }
    if (!collect) continue;
    bool sharp = false;
    const double t = edge_along(bgr, c, d, inner, r + 3.0, level, sharp);
    if (!sharp) {
      ++e.covered;  // still saturated, or a gradual fall: the glare's own boundary, not the core's edge
      continue;
    }
    if (std::abs(t - r) > std::max(1.0, 0.25 * r)) {
      ++e.covered;  // beside a glare merged with the core, its boundary continues the core's edge
      continue;
    }
    ++e.support;
    e.rss += (t - r) * (t - r);
    if (collect) edge_.push_back(c + t * d);
  }
  return e;
}

bool LedDetector::core_fits_near(const cv::Mat& bgr, const Eigen::Vector2d& p, double search_px,
                                 double radius_px, int level) const {
  // What core_evidence demands of a core inside its radius: saturated at the inner radius all
  // round. Sampled at the centre and on two rings; outside the image nothing is refuted.
  const double inner = std::max(0.6 * radius_px, radius_px - 1.5);
  const auto& rays = evidence_rays();
  const auto saturated = [&](const Eigen::Vector2d& q) {
    const int m = sample_min3(bgr, q);
    return m < 0 || m >= level;
  };
  const int steps = static_cast<int>(std::ceil(search_px / 0.5));
  for (int dv = -steps; dv <= steps; ++dv) {
    for (int du = -steps; du <= steps; ++du) {
      const Eigen::Vector2d c = p + 0.5 * Eigen::Vector2d(du, dv);
      if ((c - p).norm() > search_px || !saturated(c)) continue;
      bool fits = true;
      for (int i = 0; i < kEvidenceRays && fits; i += 2) {
        const Eigen::Vector2d& d = rays[static_cast<std::size_t>(i)];
        fits = saturated(c + inner * d) && saturated(c + 0.5 * inner * d);
      }
      if (fits) return true;
    }
  }
  return false;
}

bool LedDetector::confirm_core(const cv::Mat& bgr, int level, const Eigen::Vector2d& guess, double search_px,
                               double radius_px, int colour, Eigen::Vector2d& out) {
  // 1) Sharp core-edge crossings seen from the guess, over a reach that covers its error.
  edge_.clear();
  const auto& rays = evidence_rays();
  // The guess may lie just off the core: cast the rays from the nearest core pixel.
  Eigen::Vector2d o = guess;
  if (sample_min3(bgr, guess) < level) {
    double best = 1e9;
    const int reach = static_cast<int>(std::ceil(search_px));
    const int gu = static_cast<int>(std::lround(guess.x())), gv = static_cast<int>(std::lround(guess.y()));
    for (int v = std::max(0, gv - reach); v <= std::min(bgr.rows - 1, gv + reach); ++v) {
      const std::uint8_t* row = bgr.ptr<std::uint8_t>(v);
      for (int u = std::max(0, gu - reach); u <= std::min(bgr.cols - 1, gu + reach); ++u) {
        const double d2 = (u - guess.x()) * (u - guess.x()) + (v - guess.y()) * (v - guess.y());
        if (d2 < best && min3(row + 3 * u) >= level) {
          best = d2;
          o = Eigen::Vector2d(u, v);
        }
      }
    }
    if (best > search_px * search_px) return false;
  }
  for (int i = 0; i < kEvidenceRays; ++i) {
    const Eigen::Vector2d& d = rays[static_cast<std::size_t>(i)];
    bool sharp = false;
    const double t = edge_along(bgr, o, d, 0.0, 2.0 * radius_px + search_px + 3.0, level, sharp);
    if (sharp) edge_.push_back(o + t * d);
  }
  if (static_cast<int>(edge_.size()) < kMinSupport) return false;
  // 2) The centre of a circle of the predicted radius through most of them: a vote over centres
  //    within the search radius (crossings on a merged glare's far boundary vote elsewhere),
  //    then Gauss-Newton on the inliers.
  const double tol = std::max(1.0, 0.25 * radius_px);
  Eigen::Vector2d c = guess;
  {
    int best = -1;
    const int steps = static_cast<int>(std::ceil(search_px / 0.5));
    for (int dv = -steps; dv <= steps; ++dv) {
      for (int du = -steps; du <= steps; ++du) {
        const Eigen::Vector2d cc = guess + 0.5 * Eigen::Vector2d(du, dv);
        if ((cc - guess).norm() > search_px) continue;
        int votes = 0;
        for (const auto& p : edge_) votes += std::abs((p - cc).norm() - radius_px) <= tol ? 1 : 0;
        if (votes > best || (votes == best && (cc - guess).norm() < (c - guess).norm())) {
          best = votes;
          c = cc;
        }
      }
    }
    std::size_t w = 0;
    for (std::size_t i = 0; i < edge_.size(); ++i) {
      if (std::abs((edge_[i] - c).norm() - radius_px) <= tol) edge_[w++] = edge_[i];
    }
    edge_.resize(w);  // shrinks: no allocation
    if (static_cast<int>(edge_.size()) < kMinSupport) return false;
  }
  for (int pass = 0; pass < 2; ++pass) {
    for (int it = 0; it < 10; ++it) {
      Eigen::Matrix2d JtJ = Eigen::Matrix2d::Zero();
      Eigen::Vector2d Jte = Eigen::Vector2d::Zero();
      for (const auto& p : edge_) {
        const Eigen::Vector2d dd = c - p;
        const double len = dd.norm();
        if (len < 1e-9) continue;
        const Eigen::Vector2d j = dd / len;
        JtJ += j * j.transpose();
        Jte += j * (len - radius_px);
      }
      const Eigen::Vector2d step = JtJ.ldlt().solve(Jte);
      if (!step.allFinite()) return false;
      c -= step;
      if (step.norm() < 1e-4) break;
    }
    if (pass == 0) {
      std::size_t w = 0;
      for (std::size_t i = 0; i < edge_.size(); ++i) {
        if (std::abs((edge_[i] - c).norm() - radius_px) <= tol) edge_[w++] = edge_[i];
      }
      edge_.resize(w);  // shrinks: no allocation
      if (static_cast<int>(edge_.size()) < kMinSupport) return false;
    }
  }
  if (!c.allFinite() || (c - guess).norm() > search_px) return false;
  // 3) From that centre: no ray may miss the core, a third of them must see its edge at the
  //    radius (half of them when the centre moved from the prediction by more than the three's
  //    noise explains: a glare's boundary pulls it), and its own halo colour must show beyond
  //    the visible edge.
  const CoreEvidence e = core_evidence(bgr, c, radius_px, level, true);
  const bool moved = (c - guess).norm() > std::max(1.0, 0.2 * radius_px);
  if (e.contra > 1 || e.support < (moved ? kEvidenceRays / 2 : kMinSupport)) return false;
  // The visible edge is a circle about that centre: the crossings' spread about their mean
  // distance is small, and the mean is the predicted radius.
  double sum = 0.0, sum2 = 0.0;
  for (const auto& p : edge_) {
    const double t = (p - c).norm();
    sum += t;
    sum2 += t * t;
  }
  const double mean = sum / static_cast<double>(edge_.size());
  const double spread = std::sqrt(std::max(0.0, sum2 / static_cast<double>(edge_.size()) - mean * mean));
  if (spread > 0.45 + 0.06 * radius_px || std::abs(mean - radius_px) > 0.5 + 0.2 * radius_px) return false;
  double ch_sum = 0.0;
  for (const auto& p : edge_) {
    const Eigen::Vector2d d = (p - c).normalized();
    int ch = -255;
    for (double k = 1.0; k <= 5.0; k += 1.0) {
      const Eigen::Vector2d q = p + k * d;
      const int u = static_cast<int>(std::lround(q.x())), v = static_cast<int>(std::lround(q.y()));
      if (u < 0 || v < 0 || u >= bgr.cols || v >= bgr.rows) continue;
      ch = std::max(ch, chroma(bgr.ptr<std::uint8_t>(v) + 3 * u, colour));
    }
    ch_sum += ch;
  }
  if (ch_sum / static_cast<double>(edge_.size()) < 0.5 * params_.halo_min_excess) return false;
  out = c;
  last_support_ = e.support;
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
  // covering radius is sqrt(2)); smaller cores need every pixel. The fill runs at full resolution.
  const int stride = params_.min_core_radius_px >= 1.5 ? 2 : 1;
  const int u_end = w.x + w.width;
  for (int v = w.y; v < w.y + w.height; v += stride) {
    const std::uint8_t* row = bgr.ptr<std::uint8_t>(v);
    for (int u = w.x; u < u_end; u += stride) {
      const std::uint8_t* p = row + 3 * u;
      if (((u - w.x) & (kDarkRun - 1)) == 0 && u + kDarkRun <= u_end && max_byte(p, 3 * kDarkRun) < lv) {
        // A run of pixels none of whose bytes reaches the level holds no seed: skip it whole
        // (most of a frame is darker than the LEDs' cores).
        u += kDarkRun - stride;
        continue;
      }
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
  // The halo's colour is judged on the excess over the local background (white glare from a
  // nearby lamp adds to every channel and cancels), whatever the LEDs' hue: a saturated excess has
  // a hue (HSV's: red 0, amber ~35, green 120 deg), a faint one is white. Only candidates of one
  // colour make a valve, so lamps of another hue never join its square.
  const double m = std::max({eb, eg, er}), mn = std::max(0.0, std::min({eb, eg, er}));
  if (!(m >= params_.halo_min_excess)) return false;
  if ((m - mn) / m < kWhiteSaturation) {
    out.colour = kWhite;
    out.hue = 0.0;
    out.halo = mn;  // every channel's excess
    return out.halo >= params_.halo_min_excess;
  }
  const double bl = std::max(0.0, eb), g = std::max(0.0, eg), rr = std::max(0.0, er), span = m - mn;
  double hue = m == rr ? 60.0 * (g - bl) / span
                       : (m == g ? 120.0 + 60.0 * (bl - rr) / span : 240.0 + 60.0 * (rr - g) / span);
  if (hue < 0.0) hue += 360.0;
  out.hue = hue;
  // The channels a pixel of this hue shows most (for chroma()): its sector of the colour wheel.
  static constexpr std::array<int, 6> kSectorMask{4, 6, 2, 3, 1, 5};
  out.colour = kSectorMask[static_cast<std::size_t>(std::fmod(hue + 30.0, 360.0) / 60.0) % 6];
  out.halo = span;
  return out.halo >= params_.halo_min_excess;
}

bool LedDetector::square_fits(const std::array<Eigen::Vector2d, 4>& q, double tolerance,
                              double& misfit) const {
  const double s = params_.led_square_side_m;
  const detail::SquareFit f = detail::fit_square(q, s);
  const auto plausible = [&](double distance, double tilt) {
    return distance >= params_.min_distance_m && distance <= params_.max_distance_m &&
           tilt <= params_.max_tilt_rad;
  };
  if (f.error <= tolerance && plausible(f.distance, f.tilt)) {
    misfit = f.error;
    return true;
  }
  if (!(params_.square_reprojection_sigmas > 0.0)) return false;
  // The exact homography's perspective terms are set by the pixel noise when the square is small
  // (far away): its metric misfit then grows as 1 / size^2 and refuses true squares (a head
  // camera's 35 px one). Judge such a quadruple in the image instead: the best square pose must
  // reproject it within the noise of the centroids and of the LEDs' placement on the wheel.
  // A perspective image of a square is a parallelogram but for the foreshortening of its far
  // side (about side^2 / f): a quadruple far from one is not looked at further.
  const double focal = 0.5 * (camera_.fx + camera_.fy);
  const Eigen::Vector2d gap = (q[0] - q[1] + q[2] - q[3]) * focal;
  const double side_px =
      0.25 * focal *
      ((q[1] - q[0]).norm() + (q[2] - q[1]).norm() + (q[3] - q[2]).norm() + (q[0] - q[3]).norm());
  // The image noise of one LED: its centroid's, and its placement's seen at depth z (magnified
  // by the obliquity off the optical axis, sqrt(1 + |x|^2) in normalized coordinates).
  const Eigen::Vector2d centre = 0.25 * (q[0] + q[1] + q[2] + q[3]);
  const double oblique = std::sqrt(1.0 + centre.squaredNorm());
  const auto sigma_px = [&](double z) {
    return std::hypot(params_.centroid_sigma_px, focal * oblique * params_.led_placement_sigma_m / z);
  };
  const double k = params_.square_reprojection_sigmas;
  if (gap.norm() > 2.0 * side_px * side_px / focal + 4.0 * k * sigma_px(params_.min_distance_m)) return false;
  const detail::SquarePose p = detail::pose_square(q, s);
  if (!plausible(p.distance, p.tilt)) return false;
  const double tol_px = k * sigma_px(0.25 * (p.depth[0] + p.depth[1] + p.depth[2] + p.depth[3]));
  const double rms_px = p.rms * focal;
  if (!(rms_px <= tol_px)) return false;
  // Behind every square the metric accepts: the image test's tolerance grows as the square nears
  // (placement noise at depth z), so a steeply tilted near quadruple of three LEDs and a lamp
  // passes it too, while the true square's metric fit is the stronger evidence.
  misfit = tolerance * (1.0 + rms_px / tol_px);
  return true;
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
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (!same_colour(cands_[i], cands_[j])) continue;
      for (int k = j + 1; k < n; ++k) {
        if (!same_colour(cands_[i], cands_[k]) || !same_colour(cands_[j], cands_[k])) continue;
        for (int l = k + 1; l < n; ++l) {
          if (!same_colour(cands_[i], cands_[l]) || !same_colour(cands_[j], cands_[l]) ||
              !same_colour(cands_[k], cands_[l]))
            continue;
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
          double misfit = 0.0;
          if (!square_fits(q, params_.square_tolerance, misfit)) continue;
          const double score = misfit + 0.05 * std::log(rmax / rmin);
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
