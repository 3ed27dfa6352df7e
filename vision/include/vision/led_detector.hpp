#pragma once
/// vision::LedDetector: finds the four LEDs of the lit valve in a BGR frame (sec. 3.1).
///
/// Two modes behind one interface:
/// - kPaper: the paper's four steps, faithfully: BGR -> CIE Luv (OpenCV 8-bit), the third
///   ("V") channel, Canny(mu1, mu2), contours kept by enclosing radius and solidity, centroids of
///   one LED merged by their mean. Exactly four merged centroids = found; more = ambiguous (the
///   paper assumes one lit valve, A1, and has no geometric check). Known weakness, kept on
///   purpose: in 8-bit Luv a white-saturated core with a red halo gives Canny too small a step,
///   so red LEDs are often missed; distractors and reflections pass too. It allocates (OpenCV's
///   cvtColor/Canny/findContours manage their own memory). Step 3 smooths first with the 2D
///   Gaussian the paper's Canny begins with (cv::Canny does not).
/// - kFast (default): saturated cores found by a strided scan and a flood fill at full
///   resolution; blobs kept by size, compactness and a halo against the local background, classed
///   by its hue whatever the LEDs' colour (a dominant channel: red, green, blue; else the channels
///   near the strongest: amber, cyan, white), so lamps and specular reflections of another hue -
///   even brighter than the LEDs - never join their square; sub-pixel brightness-weighted centroids; of all
///   same-coloured quadruples, the one that best fits a square seen by this calibrated camera (the plane
///   homography's first two columns orthogonal and of equal length, a plausible distance and tilt; a small,
///   far square, whose homography the noise sets, by the best square pose's reprojection against the centroid
///   and LED placement noise instead); two disjoint such squares = ambiguous. Each chosen core is checked for
///   glare: its size must suit its depth and rays from its centroid must all start inside it (a core merged
///   with glare on one side is pulled off centre). When a core is missing or dropped, three clean LEDs
///   predict the fourth (P3P) and it is taken only where a sharp edge arc of the predicted radius shows (a
///   third of it at least; edges are measured half way down to the level beyond them, so a glare's pedestal
///   does not push them out) and no other place the three allow could hide an LED in glare: a saturated disc
///   of the core's size must fit there, and that place's pose must explain the three cores' sizes about as
///   well (recover_fourth); an LED wholly inside saturated glare is not found. After a success the next frame
///   is searched first in a window around the previous LEDs (falling back to the full frame). Allocation-free
///   after construction for frames of the configured size.

#include <vector>

#include <opencv2/core.hpp>

#include "vision/camera_model.hpp"
#include "vision/led_detection.hpp"

namespace vision {

enum class DetectorMode { kPaper, kFast };

struct LedDetectorParams {
  DetectorMode mode = DetectorMode::kFast;
  // Paper mode (sec. 3.1).
  /// Step 3's first stage (sec. 3.1: "a 2D Gaussian filter in order to attenuate noise"), which
  /// cv::Canny leaves out; kernel 0 = none. Sigma 0.5, not the classic 1.4: at mu_1, mu_2 a lit
  /// core's edge in V, a ~60-level step, sinks below mu_2 from about 1.0 (paper_detector_test).
  int paper_blur_kernel_px = 5;
  double paper_blur_sigma_px = 0.5;
  double canny_low = 100.0;        ///< mu_1
  double canny_high = 200.0;       ///< mu_2
  double led_radius_min_px = 1.5;  ///< feasible LED radius range (both modes)
  double led_radius_max_px = 40.0;
  double min_solidity = 0.8;        ///< contour area / convex hull area
  double merge_distance_px = 12.0;  ///< centroids closer than this are one LED
  // Fast mode.
  int core_level = 200;        ///< min(B,G,R) of a saturated core [0..255]
  int core_level_retry = 150;  ///< second pass (haze) when the first finds fewer than four
  /// Full-frame passes search at least this far above the frame's median min(B,G,R): under a
  /// bright veil the levels above would flood it instead of finding cores.
  int core_above_floor = 30;
  /// The smallest saturated core the seed scan must meet [px, radius]: from 1.5 px a stride of 2
  /// does (four times fewer pixels), below it every pixel is looked at.
  double min_core_radius_px = 1.0;
  double halo_min_excess = 18.0;  ///< halo: strongest channel over the weakest, above the local background
  double max_elongation = 2.2;    ///< blob's principal axes ratio (streaks are longer)
  double led_square_side_m = 0.0707;  ///< side of the LEDs' square, for the distance check
  double min_distance_m = 0.12;       ///< plausible camera-valve distances
  double max_distance_m = 4.0;
  double max_tilt_rad = 1.3;       ///< valve normal vs line of sight
  double square_tolerance = 0.25;  ///< metric misfit accepted as a square
  /// A quadruple the metric misfit refuses is still a square when the best square pose
  /// reprojects it (per-point RMS) within this many sigmas of one LED's image noise: its
  /// centroid's and its placement's on the wheel at the square's depth. The metric misfit of a
  /// small (far) square is mostly that noise, amplified. 2.5: chi^2(2) beyond 25, and a
  /// hand-fitted LED 5 mm off (3.3 sigma) still passes. 0 = metric test only.
  double square_reprojection_sigmas = 2.5;
  double centroid_sigma_px = 0.5;         ///< an LED centroid's noise [px]
  double led_placement_sigma_m = 0.0015;  ///< LEDs fitted by hand: per-axis placement error [m]
  double max_size_ratio = 2.6;            ///< largest / smallest core radius of one valve's LEDs
  /// Three LEDs of a square and a fourth merged with glare: the fourth is confirmed by the
  /// visible arc of its core's sharp edge at the place the three predict.
  bool recover_fourth = true;
  double recover_square_tolerance = 0.2;  ///< a recovered quadruple must fit this well
  bool tracking = true;
  double track_window_scale = 2.0;  ///< window = this x the previous LEDs' bounding box
  int track_window_min_px = 64;

  bool operator==(const LedDetectorParams&) const = default;
};

/// One LED-like blob (fast mode), for diagnostics.
struct LedCandidate {
  Eigen::Vector2d px = Eigen::Vector2d::Zero();  ///< sub-pixel centroid [px]
  double radius_px = 0.0;                        ///< equivalent core radius
  int colour =
      0;  ///< its halo's main channels (bit 0 blue, 1 green, 2 red): 4 red, 2 green, 6 amber/yellow, 7 white
  double hue = 0.0;   ///< of its halo's excess [deg] (HSV: red 0, amber ~35, green 120); white: 0
  double halo = 0.0;  ///< halo excess: strongest channel's over the weakest's (white: the weakest's) [levels]
};

class LedDetector {
 public:
  /// Throws std::invalid_argument on inconsistent parameters.
  LedDetector(const CameraModel& camera, const LedDetectorParams& params);

  /// Detects the four LEDs. Fast mode: allocation-free on frames of the camera's size. Never
  /// throws on bad input (kBadImage).
  LedDetection detect(const cv::Mat& bgr);

  /// Forgets the previous detection (the next frame is searched in full).
  void reset_tracking() { have_track_ = false; }

  const LedDetectorParams& params() const { return params_; }
  const CameraModel& camera() const { return camera_; }

  /// Fast mode: the candidates of the last detect() (valid until the next call).
  const std::vector<LedCandidate>& candidates() const { return cands_; }

 private:
  struct Blob {
    int n = 0, u0 = 0, v0 = 0, u1 = 0, v1 = 0;
    double su = 0, sv = 0, suu = 0, svv = 0, suv = 0;
  };

  LedDetection detect_fast(const cv::Mat& bgr, const cv::Rect& window, int level);
  LedDetection detect_paper(const cv::Mat& bgr);
  int frame_floor(const cv::Mat& bgr);
  void find_blobs(const cv::Mat& bgr, const cv::Rect& window, int level);
  bool make_candidate(const cv::Mat& bgr, const Blob& b, LedCandidate& out) const;
  LedDetection choose_square();
  /// Whether four clockwise normalized points are the square (metric within tolerance, else in the
  /// image); its misfit.
  bool square_fits(const std::array<Eigen::Vector2d, 4>& q, double tolerance, double& misfit) const;
  LedDetection complete_square(const cv::Mat& bgr, const cv::Rect& window, int level);
  /// Rays from a core's centre: how many miss the core inside r (contra) and, when collect, how
  /// many cross its edge sharply near radius r (support; their crossings in edge_) or stay
  /// saturated, fall gradually or cross far from r (covered, by glare).
  struct CoreEvidence {
    int support = 0, contra = 0, covered = 0;
    double rss = 0.0;  ///< sum of squared (crossing - r) over the support rays
  };
  double core_radius(const cv::Mat& bgr, const Eigen::Vector2d& c, int level, double blob_radius) const;
  double core_radius_at(const cv::Mat& bgr, const Eigen::Vector2d& c, int crossing, double blob_radius) const;
  CoreEvidence core_evidence(const cv::Mat& bgr, const Eigen::Vector2d& c, double r, int level, bool collect);
  /// Whether a core of this radius, saturated inside as core_evidence demands, can lie within
  /// search_px of p (an LED could hide there in glare).
  bool core_fits_near(const cv::Mat& bgr, const Eigen::Vector2d& p, double search_px, double radius_px,
                      int level) const;
  bool confirm_core(const cv::Mat& bgr, int level, const Eigen::Vector2d& guess, double search_px,
                    double radius_px, int colour, Eigen::Vector2d& out);

  CameraModel camera_;
  LedDetectorParams params_;
  bool have_track_ = false;
  std::array<Eigen::Vector2d, 4> last_{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                       Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};

  std::vector<std::uint8_t> visited_;
  std::vector<int> stack_;
  std::vector<Blob> blobs_;
  std::vector<LedCandidate> cands_;
  std::vector<std::uint8_t> floor_samples_;  ///< frame_floor()'s grid
  std::vector<Eigen::Vector2d> norm_;        ///< candidates in normalized coordinates
  std::vector<Eigen::Vector2d> edge_;        ///< confirm_core's core edge points
  int last_support_ = 0;                     ///< confirm_core's rays that saw the edge

  // Paper mode buffers.
  cv::Mat luv_, v_, smooth_, edges_;
  std::vector<std::vector<cv::Point>> contours_;
  std::vector<cv::Point> hull_;
  std::vector<Eigen::Vector2d> centroids_;
  std::vector<Eigen::Vector2d> merged_;
  std::vector<int> merged_count_;
};

}  // namespace vision
