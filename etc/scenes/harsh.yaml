# A harder variant of paper.yaml: red LEDs (a small step in OpenCV's Luv V channel), bright red and
# white distractors larger than the LEDs, strong glare, steam haze, blur and sensor noise, sloppier
# LED placement, steeper valve tilts and a less accurate robot. Same format as paper.yaml.
name: harsh

wheel:
  rim_radius: 0.055
  rim_thickness: 0.008
  hub_radius: 0.010
  hub_front: 0.010
  spoke_count: 4
  spoke_width: 0.008
  standoff: 0.09
  bgr: [30, 30, 120]

leds:
  radius_on_wheel: 0.050
  angle0_deg: 0
  front: 0.006
  led_radius: 0.004
  bgr: [40, 40, 255]       # red
  intensity: 0.9
  placement_error: 0.003

panels:
  - name: left
    position: [0.70, 0.55, 0.12]
    normal: [-0.766, -0.643, 0.0]
    size: [0.60, 0.50]
    bgr: [120, 130, 140]
    valves:
      - {name: a, at: [-0.14, 0.11], tilt_deg: [-10, 35], spoke_deg: 0}
      - {name: b, at: [0.14, 0.11], tilt_deg: [-42, 0], spoke_deg: 15}
      - {name: c, at: [-0.14, -0.11], tilt_deg: [-30, 30], spoke_deg: 30}
      - {name: d, at: [0.14, -0.11], tilt_deg: [-40, -20], spoke_deg: 10}
  - name: right
    position: [0.78, -0.45, 0.18]
    normal: [-0.866, 0.5, 0.0]
    size: [0.60, 0.50]
    bgr: [120, 130, 140]
    valves:
      - {name: a, at: [-0.14, 0.11], tilt_deg: [-20, 35], spoke_deg: 5}
      - {name: b, at: [0.14, 0.11], tilt_deg: [0, -40], spoke_deg: 40}
      - {name: c, at: [-0.14, -0.11], tilt_deg: [-42, 10], spoke_deg: 20}
      - {name: d, at: [0.14, -0.11], tilt_deg: [-30, -30], spoke_deg: 0}

lights:
  - {position: [1.1, 0.1, 0.9], radius: 0.06, bgr: [220, 240, 255], intensity: 4.0}
  - {position: [1.3, -0.6, 0.5], radius: 0.03, bgr: [40, 40, 255], intensity: 3.0}   # a red beacon
  - {panel: left, at: [0.26, 0.21], radius: 0.008, bgr: [40, 40, 255], intensity: 2.0}
  - {panel: left, at: [-0.26, -0.21], radius: 0.005, bgr: [40, 40, 255], intensity: 1.5}
  - {panel: right, at: [-0.26, 0.21], radius: 0.008, bgr: [40, 40, 255], intensity: 2.0}
  - {panel: right, at: [0.0, 0.0], radius: 0.004, bgr: [40, 40, 255], intensity: 1.0}   # LED-sized

reflections:
  - {panel: left, at: [0.0, 0.0], radius: 0.03, elongation: 6, angle_deg: 30, intensity: 1.0}
  - {panel: left, at: [0.05, -0.2], radius: 0.015, elongation: 1, intensity: 1.0}
  - {panel: right, at: [-0.02, 0.18], radius: 0.03, elongation: 3, angle_deg: -20, intensity: 1.0}
  - {panel: right, at: [0.2, -0.05], radius: 0.01, elongation: 1, intensity: 1.0}

conditions:
  ambient: 0.45
  light_dir: [0.5, -0.3, 1.0]
  exposure: 1.2
  noise_sigma: 5.0
  blur_sigma_px: 1.2
  haze: 0.25               # steam: a quarter of the light lost per metre
  haze_bgr: [190, 195, 200]
  background_bgr: [60, 60, 65]

camera_latency:            # capture -> result at the controller, drawn per frame (lock-step; the daemon
  min_s: 0.020             # measures its own): a camera's transport (Baxter's hand cameras stream
  median_s: 0.040          # 1280x800 at 20 fps over the robot's network, ~15-35 ms a frame) plus this
  p95_s: 0.070             # machine's vision thread (render and detect, 3-10 ms); see docs/results.md

randomize:
  panel_position: 0.05
  panel_yaw_deg: 8
  valve_position: 0.015
  valve_tilt_deg: 3
  spoke_deg: 45

robot:
  actuator_lag_s: 0.08
  command_timeout_s: 0.2
  encoder_noise: 0.0004
  internal_step_s: 0.001
  finger_length: 0.11
  palm_radius: 0.015
  arm_radius: 0.05         # links as 10 cm thick capsules: centre lines closer than 0.1 m touch
  start_head_pan_deg: 0
  start_q: [0.6, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]   # neutral turned 34 deg outward: clear of the panels
  errors:                  # about twice the paper's 5 mm
    joint_offset_deg: 0.3
    link_length: 0.002
    camera_position: 0.002
    camera_rotation_deg: 0.6
    head_pan_offset_deg: 0.6

turn_tolerance_deg: 10

schedule:
  - {at_s: 0, valve: right/b, priority: 1, direction: ccw, angle_deg: 90}
  - {at_s: 0, valve: left/c, priority: 2, direction: cw, angle_deg: 180}
  - {at_s: 30, valve: left/a, priority: 0, direction: cw, angle_deg: 90}
  - {at_s: 90, valve: right/d, priority: 1, direction: ccw, angle_deg: 270}
