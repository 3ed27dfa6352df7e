#include "daemon/config/scene/family_loader.hpp"

#include <cmath>
#include <filesystem>

#include "daemon/config/config_error.hpp"
#include "daemon/config/config_reader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "daemon/config/yaml_node.hpp"

namespace valved {

namespace {

constexpr double kDeg = M_PI / 180.0;

// [lo, hi] within `range`, lo <= hi; absent: the fallback.
sim::Interval interval(ConfigReader& r, std::string_view key, sim::Interval fallback, Range range,
                       double scale = 1.0) {
  if (!r.has(key)) return fallback;
  const auto a = r.numbers<2>(key, range);
  if (a[0] > a[1]) r.fail(key, "expected [lo, hi] with lo <= hi");
  return {a[0] * scale, a[1] * scale};
}

sim::IntInterval int_interval(ConfigReader& r, std::string_view key, sim::IntInterval fallback, int lo,
                              int hi) {
  if (!r.has(key)) return fallback;
  const auto a = r.numbers<2>(key, Range::closed(lo, hi));
  if (a[0] != std::floor(a[0]) || a[1] != std::floor(a[1])) r.fail(key, "expected whole numbers [lo, hi]");
  if (a[0] > a[1]) r.fail(key, "expected [lo, hi] with lo <= hi");
  return {static_cast<int>(a[0]), static_cast<int>(a[1])};
}

sim::Interval degrees(ConfigReader& r, std::string_view key, sim::Interval fallback_rad, double limit_deg) {
  return interval(r, key, fallback_rad, Range::closed(-limit_deg, limit_deg), kDeg);
}

// The LED colours a family may name (BGR, as the renderer takes them).
bool named_colour(const std::string& name, Eigen::Vector3d& bgr) {
  if (name == "green")
    bgr = {60.0, 255.0, 60.0};
  else if (name == "red")
    bgr = {40.0, 40.0, 255.0};
  else if (name == "white")
    bgr = {235.0, 240.0, 245.0};
  else if (name == "amber")
    bgr = {0.0, 175.0, 255.0};
  else
    return false;
  return true;
}

}  // namespace

sim::SceneFamily load_family(const std::string& path, const kinematics::RobotDescription& robot) {
  const YamlNode root = parse_yaml_file(path);
  ConfigReader r(root, path, "");
  sim::SceneFamily f;
  f.name = r.string("name");
  {
    const std::string base = r.string("base");
    std::filesystem::path p(base);
    if (p.is_relative()) p = std::filesystem::path(path).parent_path() / p;
    try {
      f.base = load_scene(p.string(), robot);
    } catch (const ConfigError& e) {
      r.fail("base", std::string("the base scene does not load: ") + e.what());
    }
  }
  if (auto p = r.optional_child("panels")) {
    f.panel_count = int_interval(*p, "count", f.panel_count, 1, 8);
    f.panel_azimuth = degrees(*p, "azimuth_deg", f.panel_azimuth, 120.0);
    f.panel_distance = interval(*p, "distance", f.panel_distance, Range::closed(0.3, 2.0));
    f.panel_height = interval(*p, "height", f.panel_height, Range::closed(-1.0, 1.5));
    f.panel_yaw = degrees(*p, "yaw_deg", f.panel_yaw, 60.0);
    const auto size =
        p->numbers<2>("size", {f.panel_size.x(), f.panel_size.y()}, Range::open_closed(0.1, 3.0));
    f.panel_size = {size[0], size[1]};
    f.panel_gap_m = p->number("gap", f.panel_gap_m, Range::closed(0.0, 1.0));
    p->finish();
  }
  if (auto v = r.optional_child("valves")) {
    f.valves_per_panel = int_interval(*v, "per_panel", f.valves_per_panel, 1, 12);
    f.valve_tilt = degrees(*v, "tilt_deg", f.valve_tilt, 60.0);
    f.spoke_count = int_interval(*v, "spoke_count", f.spoke_count, 3, 8);
    f.valve_spacing_m = v->number("spacing", f.valve_spacing_m, Range::open_closed(0.0, 1.0));
    v->finish();
  }
  if (auto l = r.optional_child("leds")) {
    if (l->has("colours")) {
      const std::vector<std::string> names = l->string_list("colours");
      if (names.empty()) l->fail("colours", "name at least one of green, red, white, amber");
      for (const std::string& n : names) {
        sim::LedColour c;
        c.name = n;
        if (!named_colour(n, c.bgr))
          l->fail("colours", "unknown LED colour '" + n + "' (green, red, white, amber)");
        f.led_colours.push_back(c);
      }
    }
    f.placement_error = interval(*l, "placement_error", f.placement_error, Range::closed(0.0, 0.01));
    l->finish();
  }
  if (auto c = r.optional_child("conditions")) {
    f.haze = interval(*c, "haze", f.haze, Range::closed(0.0, 0.9));
    f.noise_sigma = interval(*c, "noise_sigma", f.noise_sigma, Range::closed(0.0, 64.0));
    f.blur_sigma_px = interval(*c, "blur_sigma_px", f.blur_sigma_px, Range::closed(0.0, 20.0));
    f.ambient = interval(*c, "ambient", f.ambient, Range::closed(0.0, 1.0));
    f.exposure = interval(*c, "exposure", f.exposure, Range::open_closed(0.0, 10.0));
    c->finish();
  }
  if (auto d = r.optional_child("distractors")) {
    f.lamps = int_interval(*d, "lamps", f.lamps, 0, 20);
    f.panel_lights = int_interval(*d, "panel_lights", f.panel_lights, 0, 20);
    f.glare_streaks = int_interval(*d, "glare_streaks", f.glare_streaks, 0, 20);
    d->finish();
  }
  if (auto b = r.optional_child("robot")) {
    f.model_error_scale = interval(*b, "model_error_scale", f.model_error_scale, Range::closed(0.0, 5.0));
    b->finish();
  }
  if (auto j = r.optional_child("job")) {
    f.turn_rad = j->number("angle_deg", 90.0, Range::open_closed(0.0, 360.0)) * kDeg;
    j->finish();
  }
  r.finish();
  return f;
}

}  // namespace valved
