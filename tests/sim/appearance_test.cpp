// sim::Appearance: each knob changes the rendered image the way its documentation says, the
// defaults draw the original look, and the scene loader reads `appearance:` with errors that name
// file, line and key.
#include "sim/appearance.hpp"

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "daemon/config/config_error.hpp"
#include "sim/camera_renderer.hpp"
#include "sim_fixture.hpp"

namespace {

const vision::CameraModel kCam{};

// A wheel facing the camera 0.4 m ahead (valve x along image u, y along image v), panel behind.
sim::RenderScene wheel_scene(int spokes, bool leds, bool lit = true) {
  sim::RenderScene s;
  s.conditions.noise_sigma = 0.0;
  s.conditions.light_dir_world = Eigen::Vector3d(0.0, 0.0, -1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();  // +z toward the camera
  T.translation() = Eigen::Vector3d(0.0, 0.0, 0.4);
  sim::RenderPanel panel;
  panel.T_world_panel = T * Eigen::Translation3d(0, 0, -0.08);
  s.panels.push_back(panel);
  sim::RenderWheel w;
  w.T_world_valve = T;
  w.spoke_count = spokes;
  w.spoke_angle0_rad = 0.3;
  s.wheels.push_back(w);
  if (leds) {
    for (int k = 0; k < 4; ++k) {
      sim::RenderLed led;
      const double a = k * M_PI / 2 + 0.3;
      led.p_world = T * Eigen::Vector3d(0.05 * std::cos(a), 0.05 * std::sin(a), 0.006);
      led.normal_world = T.linear().col(2);
      led.lit = lit;
      s.leds.push_back(led);
    }
  }
  return s;
}

// The pixel one_led() projects to: a pixel centre, so that its halo is symmetric on the grid.
constexpr double kLedU = 670.0, kLedV = 404.0;

// One lit LED straight ahead on a flat background.
sim::RenderScene one_led() {
  sim::RenderScene s;
  s.conditions.noise_sigma = 0.0;
  sim::RenderLed led;
  led.p_world = Eigen::Vector3d((kLedU - kCam.cx) / kCam.fx * 0.5, (kLedV - kCam.cy) / kCam.fy * 0.5, 0.5);
  led.normal_world = Eigen::Vector3d(0.0, 0.0, -1.0);
  s.leds.push_back(led);
  return s;
}

cv::Mat render(const sim::RenderScene& s, std::uint64_t seed = 1) {
  sim::CameraRenderer r(kCam);
  cv::Mat img;
  r.render(s, Eigen::Isometry3d::Identity(), seed, img);
  return img;
}

// Pixels whose min(B,G,R) reaches 250 (a saturated core).
int saturated(const cv::Mat& img) {
  int n = 0;
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u) {
      const cv::Vec3b p = img.at<cv::Vec3b>(v, u);
      n += std::min({p[0], p[1], p[2]}) >= 250;
    }
  return n;
}

// The red channel at an offset from the LED's centre (its halo's hue is red).
int red_at(const cv::Mat& img, double du, double dv) {
  return img.at<cv::Vec3b>(static_cast<int>(std::lround(kLedV + dv)),
                           static_cast<int>(std::lround(kLedU + du)))[2];
}

TEST(Appearance, DefaultsDrawTheOriginalLook) {
  sim::RenderScene a = wheel_scene(4, true);
  a.conditions.noise_sigma = 3.0;
  a.conditions.blur_sigma_px = 0.8;
  sim::RenderScene b = a;
  b.appearance = sim::Appearance{};
  b.appearance.halo_width_scale = 1.0;
  b.appearance.core_scale = 1.0;
  EXPECT_EQ(cv::norm(render(a, 7), render(b, 7), cv::NORM_INF), 0.0);
  // And each knob does change it (no knob is silently ignored).
  for (int knob = 0; knob < 8; ++knob) {
    sim::RenderScene c = a;
    sim::Appearance& l = c.appearance;
    switch (knob) {
      case 0:
        l.halo_profile = sim::HaloProfile::kExponential;
        break;
      case 1:
        l.halo_width_scale = 1.5;
        break;
      case 2:
        l.core_scale = 0.5;
        break;
      case 3:
        l.housing_radius_m = 0.008;
        break;
      case 4:
        l.glints_per_wheel = 3;
        break;
      case 5:
        l.motion_blur_px = 6.0;
        break;
      case 6:
        l.vignetting = 0.3;
        break;
      default:
        l.shot_noise = 1.0;
        break;
    }
    EXPECT_GT(cv::norm(render(a, 7), render(c, 7), cv::NORM_L1), 0.0) << "knob " << knob;
  }
}

TEST(Appearance, VignettingDarkensTheCornersNotTheCentre) {
  sim::RenderScene s;
  s.conditions.noise_sigma = 0.0;
  s.background_bgr = Eigen::Vector3d(200, 200, 200);
  s.appearance.vignetting = 0.5;
  const cv::Mat img = render(s);
  const cv::Vec3b centre = img.at<cv::Vec3b>(static_cast<int>(kCam.cy), static_cast<int>(kCam.cx));
  EXPECT_EQ(centre[1], 200);
  for (const cv::Point corner : {cv::Point(0, 0), cv::Point(kCam.width - 1, 0), cv::Point(0, kCam.height - 1),
                                 cv::Point(kCam.width - 1, kCam.height - 1)}) {
    EXPECT_LT(img.at<cv::Vec3b>(corner)[1], 150) << corner;
    EXPECT_GT(img.at<cv::Vec3b>(corner)[1], 90) << corner;  // at most half lost
  }
}

// Runs of spoke paint on a circle between hub and rim (the panel behind is grey, spokes red).
int spoke_bars(const cv::Mat& img, double radius_px) {
  int runs = 0;
  bool prev = false, first = false;
  constexpr int kSamples = 720;
  for (int i = 0; i < kSamples; ++i) {
    const double a = 2 * M_PI * i / kSamples;
    const cv::Vec3b p = img.at<cv::Vec3b>(static_cast<int>(std::lround(kCam.cy + radius_px * std::sin(a))),
                                          static_cast<int>(std::lround(kCam.cx + radius_px * std::cos(a))));
    const bool paint = p[2] > p[0] + 40;
    if (i == 0) first = paint;
    if (paint && !prev) ++runs;
    prev = paint;
  }
  if (first && prev) --runs;  // a bar across angle 0
  return runs;
}

TEST(Appearance, FiveSpokesRenderFiveBars) {
  const double r_px = kCam.fx * 0.03 / 0.4;  // half way from hub to rim
  EXPECT_EQ(spoke_bars(render(wheel_scene(4, false)), r_px), 4);
  EXPECT_EQ(spoke_bars(render(wheel_scene(5, false)), r_px), 5);
  EXPECT_EQ(spoke_bars(render(wheel_scene(3, false)), r_px), 3);
}

TEST(Appearance, MotionBlurSpreadsAnLedAlongItsAngle) {
  sim::RenderScene s = one_led();
  const cv::Mat sharp = render(s);
  s.appearance.motion_blur_px = 16.0;
  s.appearance.motion_blur_angle = 0.0;  // along +u
  const cv::Mat along_u = render(s);
  // Along the blur the halo reaches further than without it; across it, less far (the light is
  // spread over the length).
  EXPECT_GT(red_at(along_u, 10, 0), red_at(sharp, 10, 0) + 20);
  EXPECT_LT(red_at(along_u, 0, 8), red_at(sharp, 0, 8));
  s.appearance.motion_blur_angle = M_PI / 2;  // along +v
  const cv::Mat along_v = render(s);
  EXPECT_GT(red_at(along_v, 0, 10), red_at(sharp, 0, 10) + 20);
  EXPECT_LT(red_at(along_v, 8, 0), red_at(sharp, 8, 0));
  // Spread, not moved: the halo stays symmetric about the LED.
  EXPECT_NEAR(red_at(along_u, 10, 0), red_at(along_u, -10, 0), 2);
}

TEST(Appearance, HaloProfilesShapeTheTail) {
  sim::RenderScene s = one_led();
  s.background_bgr = Eigen::Vector3d(20, 20, 20);
  const cv::Mat gauss = render(s);
  s.appearance.halo_profile = sim::HaloProfile::kExponential;
  const cv::Mat expo = render(s);
  s.appearance.halo_profile = sim::HaloProfile::kFlatTop;
  const cv::Mat flat = render(s);
  // The LED's projected radius is ~3.2 px, its halo sigma ~4.7 px and peak ~230 levels: at 3
  // sigma the Gaussian adds ~3 levels to the background's 20, the exponential ~12; inside sigma
  // the flat top stays at its plateau.
  EXPECT_LE(red_at(gauss, 14, 0), 24);
  EXPECT_GE(red_at(expo, 14, 0), 28);
  EXPECT_GT(red_at(flat, 4.5, 0), red_at(gauss, 4.5, 0) + 20);
  s.appearance.halo_profile = sim::HaloProfile::kGaussian;
  s.appearance.halo_width_scale = 2.0;
  EXPECT_GT(red_at(render(s), 12, 0), red_at(gauss, 12, 0) + 30);
}

TEST(Appearance, CoreScaleSetsTheSaturatedCoreSize) {
  sim::RenderScene s = one_led();
  const int full = saturated(render(s));  // radius ~3.2 px: ~30 px
  s.appearance.core_scale = 0.5;          // radius ~1.6 px
  const int half = saturated(render(s));
  EXPECT_GT(full, 20);
  EXPECT_GT(half, 3);
  EXPECT_LT(half, full / 2);
  s.appearance.core_scale = 0.1;
  s.appearance.core_min_px = 2.5;  // the floor wins
  const int floor = saturated(render(s));
  EXPECT_GT(floor, half);
  EXPECT_LT(floor, full);
}

TEST(Appearance, HousingDarkensARingAroundEachLed) {
  sim::RenderScene s = wheel_scene(4, true, /*lit=*/false);
  const cv::Mat plain = render(s);
  s.appearance.housing_radius_m = 0.009;
  const cv::Mat housed = render(s);
  // An LED at angle 0.3 rad, 5 cm out; 6 mm from it (beyond the lens, inside the housing), the
  // panel or rim behind is replaced by the housing's dark grey.
  const double a = 0.3, z = 0.4 - 0.006;
  const cv::Point2d c(kCam.cx + kCam.fx * 0.05 * std::cos(a) / z, kCam.cy - kCam.fy * 0.05 * std::sin(a) / z);
  for (const double ang : {0.0, 1.5, 3.0, 4.5}) {
    const cv::Point p(static_cast<int>(std::lround(c.x + kCam.fx * 0.0065 / z * std::cos(ang))),
                      static_cast<int>(std::lround(c.y + kCam.fx * 0.0065 / z * std::sin(ang))));
    const cv::Vec3b h = housed.at<cv::Vec3b>(p), o = plain.at<cv::Vec3b>(p);
    EXPECT_LT(h[2], 70) << ang;
    EXPECT_GT(o[2], h[2] + 40) << ang;
  }
}

TEST(Appearance, GlintsAreSaturatedStreaksOnTheRimOnly) {
  sim::RenderScene s = wheel_scene(4, false);
  EXPECT_EQ(saturated(render(s)), 0);
  s.appearance.glints_per_wheel = 4;
  s.appearance.glint_intensity = 1.5;
  const cv::Mat img = render(s);
  EXPECT_GT(saturated(img), 10);
  const double rim_px = kCam.fx * 0.055 / 0.396;
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u) {
      const cv::Vec3b p = img.at<cv::Vec3b>(v, u);
      if (std::min({p[0], p[1], p[2]}) < 250) continue;
      // Along the rim: within a streak's half-length of its centre line.
      EXPECT_NEAR(std::hypot(u - kCam.cx, v - kCam.cy), rim_px, 12.0) << u << "," << v;
    }
  // Fixed per wheel: the same glints in the next frame.
  EXPECT_EQ(cv::norm(img, render(s, 99), cv::NORM_INF), 0.0);
}

double patch_std(const cv::Mat& img, cv::Rect r) {
  cv::Scalar mean, sd;
  cv::meanStdDev(img(r), mean, sd);
  return sd[1];
}

TEST(Appearance, ShotNoiseGrowsWithTheSignal) {
  sim::RenderScene s;
  s.conditions.noise_sigma = 1.0;
  s.appearance.shot_noise = 1.0;
  sim::RenderPanel bright;  // a bright panel left of the centre (u 227-629), dark background right
  bright.T_world_panel =
      Eigen::Translation3d(-0.6, 0.0, 1.0) * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
  bright.width_m = bright.height_m = 1.0;
  bright.bgr = Eigen::Vector3d(200, 200, 200);
  s.panels.push_back(bright);
  s.background_bgr = Eigen::Vector3d(10, 10, 10);
  s.conditions.light_dir_world = Eigen::Vector3d(0, 0, -1);
  const cv::Mat img = render(s);
  const double dark = patch_std(img, cv::Rect(kCam.width - 200, 300, 150, 150));
  const double lit = patch_std(img, cv::Rect(300, 300, 150, 150));
  // sqrt(1 + 10) ~ 3.3 against sqrt(1 + 200) ~ 14.
  EXPECT_NEAR(dark, 3.3, 1.0);
  EXPECT_NEAR(lit, 14.2, 2.5);
}

TEST(Appearance, SceneLoaderReadsTheKeysAndNamesBadOnes) {
  const std::string dir = std::string(VALVED_BINARY_DIR);
  std::ifstream in(sim_test::etc("scenes/paper.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string good =
      text +
      "\nappearance:\n  halo_profile: flat_top\n  core_scale: 0.5\n  housing_radius: 0.008\n"
      "  glints_per_wheel: 3\n  motion_blur_px: 5\n  motion_blur_angle_deg: 90\n"
      "  vignetting: 0.2\n  shot_noise: 0.5\n";
  std::ofstream(dir + "/sim_appearance_good.yaml") << good;
  const sim::Scene s = valved::load_scene(dir + "/sim_appearance_good.yaml", sim_test::robot());
  EXPECT_EQ(s.appearance.halo_profile, sim::HaloProfile::kFlatTop);
  EXPECT_DOUBLE_EQ(s.appearance.core_scale, 0.5);
  EXPECT_DOUBLE_EQ(s.appearance.housing_radius_m, 0.008);
  EXPECT_EQ(s.appearance.glints_per_wheel, 3);
  EXPECT_NEAR(s.appearance.motion_blur_angle, M_PI / 2, 1e-12);
  EXPECT_DOUBLE_EQ(s.appearance.vignetting, 0.2);
  EXPECT_DOUBLE_EQ(s.appearance.shot_noise, 0.5);
  EXPECT_EQ(sim_test::paper().appearance, sim::Appearance{});  // none given: the original look

  const int lines = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  for (const auto& [body, key, words] :
       {std::tuple<std::string, std::string, std::string>{"  halo_profile: square\n",
                                                          "appearance.halo_profile", ""},
        {"  vignetting: 1.5\n", "appearance.vignetting", ""},
        {"  housing_radius: 0.003\n", "appearance.housing_radius", "led_radius"},
        {"  glare: 1\n", "appearance.glare", ""}}) {
    const std::string path = dir + "/sim_appearance_bad.yaml";
    std::ofstream(path) << text << "\nappearance:\n" << body;
    try {
      (void)valved::load_scene(path, sim_test::robot());
      ADD_FAILURE() << body << ": loaded";
    } catch (const valved::ConfigError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_EQ(e.line(), lines + 3) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  }
}

}  // namespace
