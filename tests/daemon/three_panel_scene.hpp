#pragma once
// A scene of three panels of 1, 3 and 4 valves at different azimuths and heights, written as a
// scene file for valved to load: more panels than the shipped config's procedure.panels (2), and
// panels of fewer valves than its valves_per_panel (4). The third is the paper's right panel.

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace testing_support {

/// Writes the scene to a fresh file named after `tag` and returns its path (the caller removes
/// it). `schedule`: the scene's operator schedule lines, or empty for none.
inline std::filesystem::path write_three_panel_scene(const std::string& tag, const std::string& schedule) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / (tag + "-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream f(file);
  f << R"(name: three_panels
wheel: {rim_radius: 0.055, rim_thickness: 0.008, hub_radius: 0.010, hub_front: 0.010, spoke_count: 4,
        spoke_width: 0.008, standoff: 0.08, bgr: [40, 50, 160]}
leds: {radius_on_wheel: 0.050, angle0_deg: 0, front: 0.006, led_radius: 0.004, bgr: [60, 255, 60],
       intensity: 1.0, placement_error: 0.0015}
panels:
  - name: high                       # 0.90 m out at 60 deg to the left, 0.25 m up
    position: [0.450, 0.779, 0.25]
    normal: [-0.5, -0.866, 0.0]
    size: [0.30, 0.30]
    valves:
      - {name: a, at: [0.0, 0.0]}
  - name: low                        # 0.95 m out at 20 deg to the left, 0.05 m up
    position: [0.893, 0.325, 0.05]
    normal: [-0.940, -0.342, 0.0]
    size: [0.40, 0.40]
    valves:
      - {name: a, at: [-0.10, 0.08]}
      - {name: b, at: [0.10, 0.08], tilt_deg: [-20, 0]}
      - {name: c, at: [0.0, -0.10]}
  - name: right                      # the paper's right panel: 0.90 m out at 35 deg to the right
    position: [0.737, -0.516, 0.15]
    normal: [-0.819, 0.574, 0.0]
    size: [0.60, 0.50]
    valves:
      - {name: a, at: [-0.14, 0.11], tilt_deg: [-15, 20], spoke_deg: 5}
      - {name: b, at: [0.14, 0.11], tilt_deg: [0, -30], spoke_deg: 40}
      - {name: c, at: [-0.14, -0.11], tilt_deg: [-35, 0], spoke_deg: 20}
      - {name: d, at: [0.14, -0.11], tilt_deg: [-25, -25], spoke_deg: 0}
conditions: {ambient: 0.6, light_dir: [0.3, 0.0, 1.0], exposure: 1.0, noise_sigma: 2.0, blur_sigma_px: 0.5,
             background_bgr: [70, 75, 80]}
camera_latency: {min_s: 0.020, median_s: 0.040, p95_s: 0.070}
robot:
  actuator_lag_s: 0.05
  command_timeout_s: 0.2
  encoder_noise: 0.0002
  internal_step_s: 0.001
  finger_length: 0.11
  palm_radius: 0.015
  arm_radius: 0.05
  start_head_pan_deg: 0
  start_q: [0.6, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]
  errors: {joint_offset_deg: 0.15, link_length: 0.001, camera_position: 0.001, camera_rotation_deg: 0.3,
           head_pan_offset_deg: 0.3}
turn_tolerance_deg: 10
)";
  if (!schedule.empty()) f << "schedule:\n" << schedule;
  return file;
}

}  // namespace testing_support
