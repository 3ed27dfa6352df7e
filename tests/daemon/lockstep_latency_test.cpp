// Lock-step sees as the robot does: each camera captures on its own fps grid (between control
// ticks), and each result reaches the control core the scene's camera latency after its capture.
#include <algorithm>
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "daemon/config/config.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "daemon/drivers/lockstep/lockstep_runner.hpp"
#include "sim/world.hpp"

namespace {

struct Paper {
  valved::Config config = valved::load_config(VALVED_SOURCE_DIR "/etc/valved.yaml");
  kinematics::RobotDescription robot = valved::load_robot(config);
  sim::Scene scene = valved::load_scene(VALVED_SOURCE_DIR "/etc/scenes/paper.yaml", robot);
};

/// The first 12 s of the scene's schedule: the head search and the arm's first views.
valved::TrialResult run_briefly(const Paper& p, const sim::Scene& scene, bool latency,
                                std::map<int, std::vector<double>>* frame_times = nullptr) {
  valved::LockstepRunner runner(p.config, p.robot, scene, 3);
  valved::RunOptions o;
  o.max_sim_time_s = 12.0;
  o.vision_latency = latency;
  if (frame_times != nullptr) {
    o.on_frame = [frame_times](double t, int c, const cv::Mat&, const fsm::CameraObservation&) {
      (*frame_times)[c].push_back(t);
    };
  }
  return runner.run(o);
}

TEST(LockstepLatency, ResultsReachTheCoreTheirDrawnLatencyAfterCapture) {
  Paper p;
  sim::Scene fixed = p.scene;
  fixed.latency = {0.1, 0.1, 0.1};  // a fixed 100 ms: five control periods
  const valved::TrialResult r = run_briefly(p, fixed, true);
  ASSERT_GT(r.vision_latency_s.size(), 50u);
  for (double d : r.vision_latency_s) {
    ASSERT_GE(d, 0.1 - 1e-9);
    ASSERT_LT(d, 0.1 + p.config.control.period_s + 1e-9);  // the wait for the next tick
  }
}

TEST(LockstepLatency, WithoutTheModelResultsAreUsedAtTheFirstTickAfterCapture) {
  Paper p;
  const valved::TrialResult r = run_briefly(p, p.scene, false);
  ASSERT_FALSE(r.vision_latency_s.empty());
  EXPECT_GE(*std::min_element(r.vision_latency_s.begin(), r.vision_latency_s.end()), 0.0);
  EXPECT_LT(*std::max_element(r.vision_latency_s.begin(), r.vision_latency_s.end()),
            p.config.control.period_s + 1e-9);
}

TEST(LockstepLatency, EachCameraDeliversFramesAtItsFps) {
  Paper p;
  p.config.cameras.head.fps = 10.0;
  std::map<int, std::vector<double>> times;
  const valved::TrialResult r = run_briefly(p, p.scene, true, &times);
  const int hand = times[1].size() > times[2].size() ? 1 : 2;
  ASSERT_GT(times[0].size(), 4u);      // the head search, until the head sees the lit set
  ASSERT_GT(times[hand].size(), 40u);  // then the working arm's hand camera
  for (const auto& [c, fps] : {std::pair<int, double>{0, 10.0}, {hand, 20.0}}) {
    for (std::size_t i = 1; i < times[c].size(); ++i) {
      // Frames come on the camera's grid; a gap is frames the state did not need.
      const double periods = (times[c][i] - times[c][i - 1]) * fps;
      EXPECT_NEAR(periods, std::round(periods), 1e-6) << "camera " << c << " at " << times[c][i];
      EXPECT_GE(std::round(periods), 1.0);
    }
  }
  EXPECT_EQ(r.frames, times[0].size() + times[1].size() + times[2].size());
}

TEST(LockstepLatency, DrawsFollowTheScenesMedianAndP95) {
  Paper p;
  sim::Scene s = p.scene;
  s.latency = {0.02, 0.045, 0.08};
  sim::World w(p.robot, s, 11);
  std::vector<double> d(20000);
  for (double& x : d) x = w.draw_frame_latency();
  std::sort(d.begin(), d.end());
  EXPECT_GE(d.front(), 0.02);
  EXPECT_NEAR(d[d.size() / 2], 0.045, 0.002);
  EXPECT_NEAR(d[static_cast<std::size_t>(0.95 * static_cast<double>(d.size()))], 0.08, 0.004);
}

}  // namespace
