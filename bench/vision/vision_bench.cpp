// The vision benchmark on 1280x800 frames, from one thread (OpenCV's own pool, left at its
// default, may spread the paper pipeline's calls over more): the paper's pipeline (the baseline:
// sec. 3.1's four steps, with the Gaussian before Canny) against the fast detector.
// - Stills (random valve poses, red and green LEDs, lamps, glare, haze): the fast detector on the
//   full frame (vision.fast_ms, .fast_speedup_vs_paper), detection rates (found and within 1.5 px
//   of the truth: .paper_detect_rate, .fast_detect_rate) and pose microseconds per call. The
//   tracker timed on the frame it has just detected (a still valve): .track_ms_same_frame,
//   .track_speedup_vs_paper_same_frame, the old meaning of .track_speedup_vs_paper, which flatters
//   it: the window holds exactly the LEDs it found.
// - A recorded approach (etc/scenes/paper.yaml, one valve lit at a time): the hand camera moves
//   in a straight line from 0.45 m to 0.2 m from the wheel, drifting 3 cm sideways, 50 frames per
//   approach; the tracker detects frame after frame in the window of the previous frame, as the
//   daemon's vision thread does, falling back to the full frame when it loses the LEDs.
//   vision.track_ms (median over every frame, fallbacks included), .sequence_paper_ms (the paper
//   pipeline on the same frames), .track_speedup_vs_paper (their ratio), .track_detect_rate and
//   .sequence_paper_detect_rate (found and within 1.5 px), .track_window_rate (found in the window).
// - The hard split's test seeds (tests/vision/hard_frames.hpp: diverse appearance, LED colours,
//   conditions, poses; dark valves and occluded LEDs): .fast_detect_rate_hard and
//   .paper_detect_rate_hard (found and within 1.5 px, of the frames showing all four LEDs), and
//   .false_poses_hard_occluded_dark (frames of a dark valve or occluded LEDs where the fast detector
//   reported one; .paper_false_poses_hard_occluded_dark for the baseline).
// --paper-blur=off runs the paper pipeline without its Gaussian (cv::Canny alone), as before it.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string_view>
#include <vector>

#include "bench_report.hpp"
#include "hard_frames.hpp"
#include "paper_scene_views.hpp"
#include "valve_frames.hpp"
#include "vision/led_detector.hpp"
#include "vision/pose_estimator.hpp"

using namespace testing_support;
using Clock = std::chrono::steady_clock;

namespace {

struct Item {
  cv::Mat img;
  std::array<Eigen::Vector2d, 4> truth;
};

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

bool correct(const vision::LedDetection& d, const std::array<Eigen::Vector2d, 4>& truth) {
  if (!d.found) return false;
  for (const auto& p : d.points) {
    double best = 1e9;
    for (const auto& t : truth) best = std::min(best, (t - p).norm());
    if (best > 1.5) return false;
  }
  return true;
}

void print_stats(const char* what, std::vector<double> v) {
  std::printf("%-10s median %.4f  p99 %.4f  worst %.4f ms\n", what, bench::percentile(v, 0.5),
              bench::percentile(v, 0.99), *std::max_element(v.begin(), v.end()));
}

// One recorded approach of the paper scene: frames and the lit valve's true LED pixels.
struct Approach {
  std::vector<cv::Mat> frames;
  std::vector<std::array<Eigen::Vector2d, 4>> truth;
};

constexpr int kApproachFrames = 50;

// The hand camera in a straight line from 0.45 m to 0.2 m in front of valve v, up to 25 deg off
// its axis, its orientation held (aimed at the wheel from the start) while it drifts 3 cm
// sideways, so the wheel grows and slides across the image.
Approach record_approach(PaperSceneViews& scene, int v, std::mt19937_64& rng, std::uint64_t seed) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  scene.light(v);
  const Eigen::Isometry3d wheel = scene.wheel();
  const double off_axis = 0.44 * u(rng), azimuth = 2 * M_PI * u(rng), drift_dir = 2 * M_PI * u(rng);
  const Eigen::Vector3d dir =
      wheel.linear() * Eigen::Vector3d(std::sin(off_axis) * std::cos(azimuth),
                                       std::sin(off_axis) * std::sin(azimuth), std::cos(off_axis));
  const Eigen::Vector3d start = wheel.translation() + 0.45 * dir;
  const Eigen::Isometry3d cam0 = PaperSceneViews::look_at(start, wheel.translation(), 2 * M_PI * u(rng));
  const Eigen::Vector3d drift =
      cam0.linear() * Eigen::Vector3d(0.03 * std::cos(drift_dir), 0.03 * std::sin(drift_dir), 0.0);
  Approach a;
  for (int k = 0; k < kApproachFrames; ++k) {
    const double s = static_cast<double>(k) / (kApproachFrames - 1);
    Eigen::Isometry3d cam = cam0;
    cam.translation() = wheel.translation() + (0.45 - 0.25 * s) * dir + s * drift;
    cv::Mat img;
    const SceneView view = scene.render(cam, seed + static_cast<std::uint64_t>(k), img);
    a.frames.push_back(img);
    a.truth.push_back(view.truth);
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Options opt = bench::parse_options(argc, argv);
  bool paper_blur = true;
  for (int i = 1; i < argc; ++i) {
    if (std::string_view(argv[i]) == "--paper-blur=off") paper_blur = false;
  }
  const int frames = opt.quick ? 40 : 200;
  const std::uint64_t seed = 2015;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  sim::CameraRenderer renderer{vision::CameraModel{}};
  std::vector<Item> items;
  std::vector<double> render_ms;
  for (int i = 0; i < frames; ++i) {
    ValveFrameSpec s;
    s.T_cam_valve = random_valve_pose(rng);
    s.led_bgr = i % 2 ? kGreen : kRed;
    s.conditions.noise_sigma = 3.0;  // fixed: the renderer rescales its noise field when sigma changes
    s.conditions.blur_sigma_px = 1.0 * u(rng);
    if (i % 6 == 5) s.conditions.haze = 0.4;
    sim::RenderScene scene = make_valve_scene(s);
    if (i % 3 == 1) {  // brighter distractor lamps
      for (int k = 0; k < 3; ++k) {
        sim::RenderLight l;
        // 12-30 cm from the wheel centre: brighter and larger than the LEDs, but not on top of
        // them (an LED inside a lamp's saturated glare is invisible to any method).
        const double a = 2 * M_PI * u(rng), rr = 0.12 + 0.18 * u(rng);
        l.p_world = s.T_cam_valve * Eigen::Vector3d(rr * std::cos(a), rr * std::sin(a), 0.03);
        l.radius_m = 0.008 + 0.01 * u(rng);
        l.intensity = 2.0 + u(rng);
        scene.lights.push_back(l);
      }
    }
    if (i % 3 == 2) {  // specular reflections
      for (int k = 0; k < 2; ++k) {
        sim::RenderReflection r;
        const double a = 2 * M_PI * u(rng), rr = 0.1 + 0.12 * u(rng);  // on the panel, off the LEDs
        r.p_world = s.T_cam_valve * Eigen::Vector3d(rr * std::cos(a), rr * std::sin(a), -0.079);
        r.radius_m = 0.006;
        r.elongation = 1.0 + 4.0 * u(rng);
        r.angle_rad = M_PI * u(rng);
        r.intensity = 1.5;
        scene.reflections.push_back(r);
      }
    }
    Item it;
    const auto t0 = Clock::now();
    renderer.render(scene, Eigen::Isometry3d::Identity(), seed + i, it.img);
    render_ms.push_back(ms_since(t0));
    const auto p = led_points_cam(s);
    for (int k = 0; k < 4; ++k) renderer.project_cam(p[k], it.truth[k]);
    items.push_back(std::move(it));
  }

  const vision::CameraModel cam;
  vision::LedDetectorParams pp;
  pp.mode = vision::DetectorMode::kPaper;
  if (!paper_blur) pp.paper_blur_kernel_px = 0;
  vision::LedDetector paper(cam, pp);
  vision::LedDetectorParams fp;
  fp.tracking = false;
  vision::LedDetector fast(cam, fp);
  vision::LedDetectorParams tp;
  vision::LedDetector tracker(cam, tp);
  vision::PoseEstimatorParams pose_params;
  pose_params.square_side_m = 0.05 * std::sqrt(2.0);
  const vision::PoseEstimator pose(cam, pose_params);

  std::vector<double> paper_ms, fast_ms, track_ms, pose_us;
  int paper_ok = 0, fast_ok = 0, track_ok = 0, tracked = 0;
  for (const Item& it : items) {
    auto t0 = Clock::now();
    const auto dp = paper.detect(it.img);
    paper_ms.push_back(ms_since(t0));
    paper_ok += correct(dp, it.truth);

    t0 = Clock::now();
    const auto df = fast.detect(it.img);
    fast_ms.push_back(ms_since(t0));
    fast_ok += correct(df, it.truth);

    // Tracking: the previous frame of a still valve was this one.
    tracker.reset_tracking();
    (void)tracker.detect(it.img);
    t0 = Clock::now();
    const auto dt = tracker.detect(it.img);
    const double t_ms = ms_since(t0);
    if (dt.tracked) {
      track_ms.push_back(t_ms);
      ++tracked;
    }
    track_ok += correct(dt, it.truth);

    if (df.found) {
      vision::ValvePose vp;
      constexpr int kReps = 20;
      t0 = Clock::now();
      for (int r = 0; r < kReps; ++r) (void)pose.estimate(df.points, vp);
      pose_us.push_back(ms_since(t0) * 1000.0 / kReps);
    }
  }
  // The recorded approaches: the tracker frame after frame, the paper pipeline on the same frames.
  PaperSceneViews paper_scene(seed);
  const int approaches = opt.quick ? 2 : paper_scene.valve_count();
  std::vector<double> seq_track_ms, seq_paper_ms;
  int seq_frames = 0, seq_track_ok = 0, seq_windowed = 0, seq_paper_ok = 0;
  for (int a = 0; a < approaches; ++a) {
    const Approach ap =
        record_approach(paper_scene, a, rng, seed * 1000 + 100 * static_cast<std::uint64_t>(a));
    tracker.reset_tracking();
    for (std::size_t k = 0; k < ap.frames.size(); ++k) {
      auto t0 = Clock::now();
      const auto dt = tracker.detect(ap.frames[k]);
      seq_track_ms.push_back(ms_since(t0));
      seq_track_ok += correct(dt, ap.truth[k]);
      seq_windowed += dt.tracked;
      t0 = Clock::now();
      const auto dp = paper.detect(ap.frames[k]);
      seq_paper_ms.push_back(ms_since(t0));
      seq_paper_ok += correct(dp, ap.truth[k]);
      ++seq_frames;
    }
  }

  // The hard split's test seeds, never looked at while tuning.
  const int hard_frames = opt.quick ? 150 : 600;
  int hard_visible = 0, hard_fast_ok = 0, hard_paper_ok = 0, hard_negatives = 0, hard_fast_false = 0,
      hard_paper_false = 0;
  {
    cv::Mat img;
    for (int i = 0; i < hard_frames; ++i) {
      const std::uint64_t hs = kHardTestSplit + static_cast<std::uint64_t>(i);
      const HardFrame f = make_hard_frame(hs, cam);
      renderer.render(f.scene, Eigen::Isometry3d::Identity(), hs, img);
      const auto df = fast.detect(img);
      const auto dp = paper.detect(img);
      if (f.kind == HardFrame::kVisible) {
        ++hard_visible;
        hard_fast_ok += df.found && match_error(df.points, f.truth) <= 1.5;
        hard_paper_ok += dp.found && match_error(dp.points, f.truth) <= 1.5;
      } else {
        ++hard_negatives;
        hard_fast_false += df.found;
        hard_paper_false += dp.found;
      }
    }
  }

  std::printf("vision bench: %d frames 1280x800, seed %llu, one thread\n", frames,
              static_cast<unsigned long long>(seed));
  print_stats("render", render_ms);
  print_stats("paper", paper_ms);
  print_stats("fast", fast_ms);
  if (!track_ms.empty()) print_stats("track", track_ms);
  std::printf("tracked %d/%d, tracking-mode correct %d/%d\n", tracked, frames, track_ok, frames);
  std::printf("approaches: %d x %d frames of etc/scenes/paper.yaml, 0.45 -> 0.2 m\n", approaches,
              kApproachFrames);
  print_stats("seq paper", seq_paper_ms);
  print_stats("seq track", seq_track_ms);
  std::printf("tracker correct %d/%d (%d in the window), paper correct %d/%d\n", seq_track_ok, seq_frames,
              seq_windowed, seq_paper_ok, seq_frames);

  std::printf(
      "hard test split: %d frames; fast correct %d/%d, paper %d/%d; reported on %d dark/occluded: "
      "fast %d, paper %d\n",
      hard_frames, hard_fast_ok, hard_visible, hard_paper_ok, hard_visible, hard_negatives, hard_fast_false,
      hard_paper_false);

  bench::Report rep;
  const double paper_med = bench::percentile(paper_ms, 0.5);
  const double fast_med = bench::percentile(fast_ms, 0.5);
  const double track_med = track_ms.empty() ? std::nan("") : bench::percentile(track_ms, 0.5);
  rep.set("vision.paper_ms", paper_med);
  rep.set("vision.fast_ms", fast_med);
  rep.set("vision.track_ms_same_frame", track_med);
  rep.set("vision.fast_speedup_vs_paper", paper_med / fast_med);
  rep.set("vision.track_speedup_vs_paper_same_frame", paper_med / track_med);
  const double seq_track_med = bench::percentile(seq_track_ms, 0.5);
  const double seq_paper_med = bench::percentile(seq_paper_ms, 0.5);
  const double n_seq = static_cast<double>(seq_frames);
  rep.set("vision.track_ms", seq_track_med);
  rep.set("vision.sequence_paper_ms", seq_paper_med);
  rep.set("vision.track_speedup_vs_paper", seq_paper_med / seq_track_med);
  rep.set("vision.track_detect_rate", seq_track_ok / n_seq);
  rep.set("vision.track_window_rate", seq_windowed / n_seq);
  rep.set("vision.sequence_paper_detect_rate", seq_paper_ok / n_seq);
  rep.set("vision.paper_detect_rate", static_cast<double>(paper_ok) / frames);
  rep.set("vision.fast_detect_rate", static_cast<double>(fast_ok) / frames);
  rep.set("vision.fast_detect_rate_hard", static_cast<double>(hard_fast_ok) / hard_visible);
  rep.set("vision.paper_detect_rate_hard", static_cast<double>(hard_paper_ok) / hard_visible);
  rep.set("vision.false_poses_hard_occluded_dark", hard_fast_false);
  rep.set("vision.paper_false_poses_hard_occluded_dark", hard_paper_false);
  rep.set("vision.pose_us", pose_us.empty() ? std::nan("") : bench::percentile(pose_us, 0.5));
  return rep.finish(opt) ? 0 : 1;
}
