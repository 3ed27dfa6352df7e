# A scene family: every trial of `valve-eval --family` draws its scene from these ranges by the
# trial's seed. What is not drawn (the wheel's geometry, the robot, camera latency) comes from
# the base scene. Ranges are [lo, hi], drawn uniformly. A drawn valve that no arm can do the
# whole job on (standoff, line, the full turn, retract, inside the joint limits) or that the head
# camera cannot see during its sweep is left out before the trial (summary.json counts them:
# excluded_unreachable, excluded_unseen), and the operator lights one of the others.
name: plant
base: ../paper.yaml

panels:
  count: [1, 3]
  azimuth_deg: [-70, 70]   # panel centre about the base z axis, 0 straight ahead, + to the left
  distance: [0.70, 0.95]   # panel centre from the base z axis [m]
  height: [-0.05, 0.35]    # panel centre height in the base frame [m]
  yaw_deg: [-15, 15]       # turned about z from facing the robot
  size: [0.60, 0.50]
  gap: 0.05                # panels' edges at least this far apart [m]

valves:
  per_panel: [1, 4]        # anywhere on the face, wheels inside its edges
  tilt_deg: [-40, 40]      # about the panel's x and y axes, each drawn; any spoke angle
  spoke_count: [4, 4]
  spacing: 0.17            # wheel centres at least this far apart [m]

leds:
  colours: [green, red, white, amber]   # one per trial, every wheel
  placement_error: [0, 0.003]           # per-axis sigma of hand-fitted LEDs [m]

conditions:
  haze: [0, 0.2]
  noise_sigma: [1, 5]      # up to harsh.yaml's
  blur_sigma_px: [0, 1.2]
  ambient: [0.45, 0.7]
  exposure: [0.9, 1.2]

distractors:
  lamps: [0, 3]            # lamps around and above, white or the LEDs' colour
  panel_lights: [0, 3]     # LED-sized lights of the LEDs' colour on the panels' faces
  glare_streaks: [0, 3]    # specular streaks near wheels

robot:
  model_error_scale: [0, 1.5]   # times the base scene's model errors (paper: about 5 mm)

job:
  angle_deg: 90
