// sim.render_ms: one 1280x800 frame of the paper scene (a lit valve, distractors, glare, blur,
// noise), one thread; sim.step_us: World::step over one 20 ms control period (both arms
// moving, contact checks against every valve). Baselines in the same process: filling a
// frame of the same size (memory bandwidth) and one arm's forward kinematics.
#include <chrono>
#include <cstdio>
#include <vector>

#include "bench_report.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "sim/world.hpp"

namespace {

using Clock = std::chrono::steady_clock;

template <class F>
std::vector<double> time_us(int n, F&& f) {
  std::vector<double> t;
  t.reserve(n);
  for (int i = 0; i < n; ++i) {
    const auto a = Clock::now();
    f(i);
    t.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count());
  }
  return t;
}

void add(bench::Report& r, const std::string& name, const std::vector<double>& us, double scale) {
  r.set(name, bench::percentile(us, 0.5) * scale);
  r.set(name + "_p99", bench::percentile(us, 0.99) * scale);
  r.set(name + "_worst", bench::percentile(us, 1.0) * scale);
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Options opt = bench::parse_options(argc, argv);
  const std::string etc = std::string(VALVED_SOURCE_DIR) + "/etc/";
  const auto robot = valved::load_robot_description(etc + "robot/baxter.yaml");
  const sim::Scene scene = valved::load_scene(etc + "scenes/paper.yaml", robot);
  const sim::Scene harsh = valved::load_scene(etc + "scenes/harsh.yaml", robot);
  const int frames = opt.quick ? 30 : 200;
  const int steps = opt.quick ? 200 : 2000;
  bench::Report report;

  sim::World world(robot, scene, 1);
  world.set_head_position(0.61);  // the left panel, valve left/b lit by the schedule
  cv::Mat img;
  world.render(sim::CameraId::kHead, img);  // warm-up: buffers, page faults
  const auto render = time_us(frames, [&](int) { world.render(sim::CameraId::kHead, img); });
  add(report, "sim.render_ms", render, 1e-3);

  sim::World hw(robot, harsh, 1);
  hw.set_head_position(0.61);
  hw.render(sim::CameraId::kHead, img);
  const auto render_h = time_us(frames, [&](int) { hw.render(sim::CameraId::kHead, img); });
  report.set("sim.render_harsh_ms", bench::percentile(render_h, 0.5) * 1e-3);

  // Hand camera close to a panel: the wheels fill much of the frame.
  const auto render_hand = time_us(frames, [&](int) { world.render(sim::CameraId::kLeftHand, img); });
  report.set("sim.render_hand_ms", bench::percentile(render_hand, 0.5) * 1e-3);

  cv::Mat fill(800, 1280, CV_8UC3);
  const auto base = time_us(frames, [&](int i) { fill.setTo(cv::Scalar(i & 255, 7, 9)); });
  report.set("sim.render_vs_frame_fill", bench::percentile(render, 0.5) / bench::percentile(base, 0.5));

  // Three cameras at 20 fps: the fraction of one core the renderer needs.
  const double worst_cam = std::max({bench::percentile(render, 0.5), bench::percentile(render_h, 0.5),
                                     bench::percentile(render_hand, 0.5)});
  report.set("sim.three_cameras_20fps_core_fraction", 3.0 * 20.0 * worst_cam * 1e-6);

  sim::JointVector cmd;
  cmd << 0.2, -0.1, 0.3, 0.2, -0.4, 0.1, 0.5;
  const auto step = time_us(steps, [&](int i) {
    const double s = (i / 100) % 2 == 0 ? 1.0 : -1.0;
    world.set_arm_velocity(kinematics::Side::kLeft, s * cmd);
    world.set_arm_velocity(kinematics::Side::kRight, -s * cmd);
    world.step(0.02);
  });
  add(report, "sim.step_us", step, 1.0);
  report.set("sim.step_internal_steps", 0.02 / scene.robot.internal_step_s);

  const kinematics::Arm arm(robot.arm(kinematics::Side::kLeft));
  kinematics::ArmData data;
  sim::JointVector q = sim::JointVector::Zero();
  double sink = 0.0;
  const auto fk = time_us(steps, [&](int i) {
    for (int k = 0; k < 100; ++k) {
      q[0] = 1e-4 * (i + k);
      sink += kinematics::forward(arm, data, q).translation().x();
    }
  });
  report.set("sim.step_vs_fk", bench::percentile(step, 0.5) / (bench::percentile(fk, 0.5) / 100.0));
  if (sink == 42.0) std::printf(" ");
  return report.finish(opt) ? 0 : 1;
}
