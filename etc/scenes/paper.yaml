# The paper's setup (Faria et al. 2015, sec. 5.1): two task panels in front of the robot, left
# and right, each with four handwheel valves at different positions and orientations; wheels of
# 55 mm radius with a hub and four spokes; four LEDs on each wheel; 12 mm gripper fingers.
# Units: m, s; angles in degrees where a key ends in _deg. Colours are BGR, 0..255.
#
# Frames (see sim/include/sim/scene.hpp): base = Baxter base (x forward, y left, z up). A panel's
# frame has z = `normal` (its face's outward normal), y = `up` projected on the face, x = y cross z
# (to the right as seen from the front). A valve sits at `at` [x, y] on its panel, `standoff`
# in front of the face, its axis tilted by `tilt_deg` [about panel x, then about panel y]
# (negative x tilt: the wheel faces up). Its first spoke lies `spoke_deg` from the valve x axis.
# Wheel angles are positive counter-clockwise as seen from the front; "cw" turns negative.
name: paper

wheel:                     # defaults for every valve; any valve may override any of these
  rim_radius: 0.055        # paper: 55 mm wheel radius (rim centre line)
  rim_thickness: 0.008     # rim tube diameter
  hub_radius: 0.010        # hub and stem; the fingers straddle it (inner faces at +-17.25 mm)
  hub_front: 0.010         # hub face in front of the rim's mid-plane
  spoke_count: 4
  spoke_width: 0.008
  standoff: 0.08           # panel face -> wheel mid-plane
  bgr: [40, 50, 160]

leds:                      # four per wheel, on the spokes at 50 mm (vision.led_square_side_m 0.0707):
  radius_on_wheel: 0.050   # the fingers then belong midway between two LEDs, which is where the
  angle0_deg: 0            # roll phi of eq. (3) puts them (between the spokes)
  front: 0.006             # LED lens in front of the mid-plane
  led_radius: 0.004        # 5 mm LEDs' emitting disc
  bgr: [60, 255, 60]       # green (the paper does not say; red is the harder case, see harsh.yaml)
  intensity: 1.0
  placement_error: 0.0015  # per-axis sigma of hand-fitted LEDs (the paper's test 18 failed on this)

panels:
  - name: left
    position: [0.737, 0.516, 0.15]   # 0.90 m out at 35 deg to the left
    normal: [-0.819, -0.574, 0.0]    # facing the robot
    size: [0.60, 0.50]
    bgr: [150, 155, 160]
    valves:
      - {name: a, at: [-0.14, 0.11], tilt_deg: [0, 0], spoke_deg: 0}
      - {name: b, at: [0.14, 0.11], tilt_deg: [-30, 0], spoke_deg: 15}
      - {name: c, at: [-0.14, -0.11], tilt_deg: [-20, 25], spoke_deg: 30}
      - {name: d, at: [0.14, -0.11], tilt_deg: [-40, -15], spoke_deg: 10}
  - name: right
    position: [0.737, -0.516, 0.15]
    normal: [-0.819, 0.574, 0.0]
    size: [0.60, 0.50]
    bgr: [150, 155, 160]
    valves:
      - {name: a, at: [-0.14, 0.11], tilt_deg: [-15, 20], spoke_deg: 5}
      - {name: b, at: [0.14, 0.11], tilt_deg: [0, -30], spoke_deg: 40}
      - {name: c, at: [-0.14, -0.11], tilt_deg: [-35, 0], spoke_deg: 20}
      - {name: d, at: [0.14, -0.11], tilt_deg: [-25, -25], spoke_deg: 0}

lights:                    # distractors: not LEDs of a valve
  - {position: [1.2, 0.0, 1.0], radius: 0.05, bgr: [220, 240, 255], intensity: 2.0}   # ceiling lamp
  - {panel: left, at: [0.26, 0.21], radius: 0.006, bgr: [60, 255, 60], intensity: 1.0} # a green indicator
  - {panel: right, at: [-0.26, 0.21], radius: 0.006, bgr: [40, 40, 255], intensity: 1.0}

reflections:               # glare on the panels' painted steel
  - {panel: left, at: [0.0, 0.0], radius: 0.02, elongation: 4, angle_deg: 30, intensity: 0.8}
  - {panel: right, at: [-0.02, 0.18], radius: 0.025, elongation: 2, angle_deg: -20, intensity: 0.7}

conditions:
  ambient: 0.6
  light_dir: [0.3, 0.0, 1.0]
  exposure: 1.0
  noise_sigma: 2.0         # grey levels
  blur_sigma_px: 0.5
  haze: 0.0
  background_bgr: [70, 75, 80]

# appearance:             # how the cameras draw the scene (sim::Appearance); omitted = these defaults,
#   halo_profile: gaussian   # the renderer's original look. gaussian | exponential | flat_top
#   halo_width_scale: 1.0    # x every emitter's halo width
#   core_scale: 1.0          # an LED's saturated core = max(core_min_px, core_scale x projected radius)
#   core_min_px: 1.0
#   housing_radius: 0.0      # [m] dark ring around each LED (0: none; else > leds.led_radius)
#   housing_bgr: [45, 45, 50]
#   glints_per_wheel: 0      # specular streaks along each rim, fixed per wheel by glint_seed
#   glint_intensity: 1.0
#   glint_length_px: 10.0
#   glint_width_px: 1.2
#   glint_seed: 0
#   motion_blur_px: 0.0      # linear blur length (below 1: none) ...
#   motion_blur_angle_deg: 0 # ... and direction in the image, from +u toward +v
#   vignetting: 0.0          # corners darkened by this fraction
#   shot_noise: 0.0          # noise variance grows by this x the level (noise_sigma is then the read noise)

camera_latency:            # capture -> result at the controller, drawn per frame (lock-step; the daemon
  min_s: 0.020             # measures its own): a camera's transport (Baxter's hand cameras stream
  median_s: 0.040          # 1280x800 at 20 fps over the robot's network, ~15-35 ms a frame) plus this
  p95_s: 0.070             # machine's vision thread (render and detect, 3-10 ms); see docs/results.md

randomize:                 # each trial's seed draws the scene within these (uniform +-)
  panel_position: 0.03
  panel_yaw_deg: 5
  valve_position: 0.01
  valve_tilt_deg: 5
  spoke_deg: 45

robot:
  actuator_lag_s: 0.05
  command_timeout_s: 0.2   # Baxter's velocity mode stops the arm without fresh commands
  encoder_noise: 0.0002    # rad (a 14-bit encoder's step is 0.00038 rad)
  internal_step_s: 0.001
  finger_length: 0.11
  palm_radius: 0.015
  arm_radius: 0.05         # links as 10 cm thick capsules: centre lines closer than 0.1 m touch
  start_head_pan_deg: 0
  start_q: [0.6, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]   # neutral turned 34 deg outward: clear of the panels
  errors:                  # true robot vs nominal model: about 5 mm at the gripper (paper sec. 5.1)
    joint_offset_deg: 0.15
    link_length: 0.001
    camera_position: 0.001
    camera_rotation_deg: 0.3
    head_pan_offset_deg: 0.3

turn_tolerance_deg: 10

schedule:                  # the operator: which valve lights when, priority, turn
  - {at_s: 0, valve: left/b, priority: 1, direction: cw, angle_deg: 90}
  - {at_s: 0, valve: right/c, priority: 2, direction: ccw, angle_deg: 90}
  - {at_s: 60, valve: left/d, priority: 1, direction: ccw, angle_deg: 180}
  - {at_s: 120, valve: right/a, priority: 1, direction: cw, angle_deg: 90}
