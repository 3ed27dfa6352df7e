// The vision benchmark: on the same rendered 1280x800 frames, one thread, the paper's pipeline
// (the baseline) against the fast detector on the full frame and in its tracking window;
// detection rates (found and within 1.5 px of the truth); pose microseconds per call.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

#include "bench_report.hpp"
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

}  // namespace

int main(int argc, char** argv) {
  const bench::Options opt = bench::parse_options(argc, argv);
  const int frames = opt.quick ? 40 : 200;
  const std::uint64_t seed = 2015;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  sim::CameraRenderer renderer{sim::CameraIntrinsics{}};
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
  std::printf("vision bench: %d frames 1280x800, seed %llu, one thread\n", frames,
              static_cast<unsigned long long>(seed));
  print_stats("render", render_ms);
  print_stats("paper", paper_ms);
  print_stats("fast", fast_ms);
  if (!track_ms.empty()) print_stats("track", track_ms);
  std::printf("tracked %d/%d, tracking-mode correct %d/%d\n", tracked, frames, track_ok, frames);

  bench::Report rep;
  const double paper_med = bench::percentile(paper_ms, 0.5);
  const double fast_med = bench::percentile(fast_ms, 0.5);
  const double track_med = track_ms.empty() ? std::nan("") : bench::percentile(track_ms, 0.5);
  rep.set("vision.paper_ms", paper_med);
  rep.set("vision.fast_ms", fast_med);
  rep.set("vision.track_ms", track_med);
  rep.set("vision.fast_speedup_vs_paper", paper_med / fast_med);
  rep.set("vision.track_speedup_vs_paper", paper_med / track_med);
  rep.set("vision.paper_detect_rate", static_cast<double>(paper_ok) / frames);
  rep.set("vision.fast_detect_rate", static_cast<double>(fast_ok) / frames);
  rep.set("vision.pose_us", pose_us.empty() ? std::nan("") : bench::percentile(pose_us, 0.5));
  return rep.finish(opt) ? 0 : 1;
}
