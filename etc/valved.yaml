# valved configuration. SI units (m, s, rad) unless a key says otherwise.
# Values marked "paper" are those of Faria et al. 2015. Relative paths are relative to this file.
# A key left out has its default (valved --check-config prints every value in effect): this file
# sets what differs from the defaults, and restates a default only where its comment says why.

control:                    # sec. 5.2, eqs. (11)-(15)
  period_s: 0.02            # paper: 20 ms control loop
  kp: 0.8                   # paper: position gain [1/s]
  ko: 0.7                   # paper: orientation gain [rad/s]
  kj: 20                    # paper: joint-limit avoidance gain of eq. (14)
  damping_min: 0.001        # bounds on the DLS damping lambda = |e|/w(q) of eq. (12)
  damping_max: 0.05         # 0.2 stalls near-singular targets: lambda = |e|/w hits the cap long before |e| is small
  line_damping_max: 0.01    # on the straight lines: lambda = |e|/w sits at the cap there and would bend them
  line_kp: 3.0              # position gain tracking a line: at kp's 0.8 the arm lagged 4 mm sideways over 15 cm,
                            # at 2.0 the tips still went in 8 mm off the axis from 4.4 at the standoff (trial 51)
  plan_retreat_m: 0.1       # a planned joint-space move first backs the gripper straight out this far
  arm_near_m: 0.3           # moves back along the gripper axis (that one, the return's) stop where they close on
                            # the other arm inside this: an arm working across backs into the other's shoulder
  arm_keep_out_m: 0.15      # a planned move keeps its centre line this far from the other arm's (links ~0.1 m thick)
  arm_guard_m: 0.11         # no command brings the two arms' centre lines closer than this (0: off)
  swing_s0_rad: 1.5         # a planned joint-space move swinging s0 further (an arm from its park to the
  swing_s1_rad: -1.9        # other panel) lifts s1 to this and bends e1 to at least this first, then swings:
  swing_e1_rad: 2.0         # the hand crosses high, over the panels, not through their wheels
  plan_joint_speed: 1.0     # fastest joint of a planned joint-space move [rad/s] (within joint_speed_limit)
  joint_speed_limit: 1.0    # |qdot| cap [rad/s], below Baxter's 1.5 / 4.0 rad/s
  joint_limit_margin: 0.02  # keep this far inside the position limits [rad]
  min_speed_m_s: 0.01       # the regulation's floor above tolerance: eq. (11)'s exponential tail took
  min_angular_speed_rad_s: 0.05  # seconds per pose (the orientation error decays at ko/2)
  joint_accel_limit: 6.0    # commands ramp (never jump) at most this fast [rad/s^2]
  stall_timeout_s: 4.0      # no progress toward a pose this long: unreachable
  vision_down_s: 2.0        # an active camera silent this long is reported as a fault

# cameras: every camera is the paper's by default (sec. 5.1: 1280x800 at 20 fps, f = 402.3 px,
# cx = 669.6, cy = 404.3 px, no distortion) rendered by the simulator (device: sim). A calibrated
# camera gives its numbers here, e.g.
# cameras:
#   head: {device: 0, fx: 405.1, fy: 405.3, cx: 661.2, cy: 399.8, distortion: {k1: 0.01}}
#   left_hand: {device: dds}  # sensor_msgs Image_ on cameras.left_hand.topic (Baxter's
#                             # rt/cameras/left_hand_camera/image); README, "Cameras over DDS"

hand_camera:                # where each hand camera sits on its hand (R_ec and the offsets of eq. (5)):
  {}                        # robot/baxter.yaml's hand_to_camera unless calibrated here, e.g.
  # left: {xyz: [0.03825, 0.012, 0.015355], rpy: [0.0, 0.0, -1.57079633]}   # hand -> optical frame

vision:                     # sec. 3.1, 3.2
  detector: fast            # fast (default) or paper (the four steps of sec. 3.1)
  pose: ippe                # ippe (default) or posit (the paper's coplanar iterative method)
  canny_low: 100            # paper: mu_1
  canny_high: 200           # paper: mu_2
  led_square_side_m: 0.0707107 # LEDs at 50 mm from the wheel centre, 90 deg apart
  led_front_m: 0.006        # LEDs stand this far in front of the wheel's mid-plane
  head_square_tolerance: 0.6  # the head camera sees the square ~35 px across: noisier
  wheel_plane: rim          # hand cameras: wheel plane and centre from the rim's ellipse, roll from the LEDs (leds: IPPE only)
  rim_radius_m: 0.055       # the wheel's rim: centre-line radius,
  rim_thickness_m: 0.008    # width seen face-on,
  rim_bgr: [40, 50, 160]    # and paint colour (B, G, R), which the rim is found by

procedure:                  # sec. 4
  roi_band: [0.4, 0.6]      # region R of Fig. 8, as fractions of the image width
  looking_radius_m: 0.65    # r of p_l = [r cos(theta), r sin(theta), z_l] (base x forward; the paper measures theta from y)
  looking_height_m: 0.45    # z_l
  looking_pitch_rad: 0.9    # the looking camera looks down at the panel (Baxter reaches that easily)
  looking_distance_m: 0.39  # with the head's fix on the valve: where p_l sees it nearer than 0.6 of this, farther
                            # than 1.5, or off its view axis, the camera looks from this far on that axis instead
                            # (p_l above is this far from a panel at the paper's 0.9 m), never farther out than r
  zoom_distance_m: 0.25     # d
  zoom_frontal_weight: 0.5  # step 3: camera between the line of sight (0) and the wheel normal (1)
  retreat_beyond_m: 0.1     # step 2 from beyond r plus this (an arm at rest): straight in to r first
  zoom_via_m: 0.10          # step 3 first goes out to d + this on its view axis, then straight in
  filter_gate_rad: 1.3      # paper: drop |alpha|, |beta| > 1.3 rad
  filter_sigmas: 2          # paper: drop estimates beyond two standard deviations
  t_wait_s: 4               # T_wait
  approach_margin_m: 0.01   # paper: the security value subtracted from d_t (the default, restated beside the
                            # depth it is taken from)
  centring_tolerance_m: 0.004   # step 3: the valve this close to the optical axis is centred
  zoom_limit_factor: 1.5        # step 3 stopped short by the arm's reach: estimate from within 1.5 d
  search_shift_s: 1.5           # step 2: nothing seen this long: look again from beside the looking pose
  search_shift_m: 0.08          # ... this far across the bearing (three quarters of it up or down)
  reach_check_after_s: 1.0      # step 3: can this arm (or else the other) make steps 5-6? asked this late
  reach_good_margin: 0.05       # ... with less joint-limit margin than this (0..1) the other arm, if it has it
  return_backoff_m: 0.1         # step 6d: back off along the axis before retracing a joint-space move
  refine_samples: 5             # step 5: re-measure the centre at the standoff (cancels arm model error)
  approach_standoff_m: 0.15     # step 5: gripper endpoint to the wheel before the straight line
  insertion_depth_m: 0.035      # step 6: fingertips past the wheel plane, less approach_margin_m
  approach_speed_m_s: 0.07
  approach_servo_gain: 0.3      # step 6a: the hand camera corrects the line's end sideways (fraction per frame)
  approach_servo_max_m: 0.01    # ... by at most this much
  turn_play_deg: 10.5           # the fingers turn this far before they push: 2 to 19 deg over 31 traced
                                # turns, so the middle keeps an unwatched turn within 9 deg
  max_turn_extra_deg: 9         # turn on at most this much when the LEDs say the wheel fell short: the
                                # rest of the play's spread (a larger shortfall is a bad view)
  turn_verify_short_deg: 8      # step 6c: back at the standoff the camera sees the whole wheel; this far
                                # short of the asked turn, the arm goes in once more for the rest (0: off)
  switched_off_s: 1.0           # steps 5-6: no LEDs this long means the valve was switched off
  park_backoff_m: 0.2           # an arm parked from near a wheel backs out this far along its axis first
  park_left_rad: [1.5, -0.6, 0.0, 2.0, 0.0, 1.0, 0.0]    # the idle arm waits here, folded and swung back
  park_right_rad: [-1.5, -0.6, 0.0, 2.0, 0.0, 1.0, 0.0]  # beside its shoulder, while the other works across
  # spoke_count (4) and led_spoke_offset_rad (0) are the wheel type: its spokes, and the LEDs' angle
  # from the first spoke; panels (2) and valves_per_panel (4) the operator's PANEL/VALVE names on a
  # real robot (a scene gives its own); max_turn_deg (360) the largest turn accepted;
  # not_found_sweeps (2) the head's full sweeps of its range before a lit valve is not found.

robot:
  model: robot/baxter.yaml  # the default, restated: the one file a robot's own calibration replaces

# backend: the simulator by default (kind: sim, scene: scenes/paper.yaml, seed: 1, time_scale: 1.0);
# a robot's deployment names its own here (kind: dds; etc/valved-baxter.yaml, docs/dds-robot.md).
# With kind: dds the scene file is the plant's valve layout only, and backend.topics are the
# robot's DDS topics, Baxter's through a ROS 2 bridge by default (ROS /a/b is DDS rt/a/b):
#   topics:
#     joint_states: rt/robot/joint_states               # sensor_msgs/JointState in, ~100 Hz
#     left_command: rt/robot/limb/left/joint_command    # baxter_core_msgs/JointCommand out (VELOCITY)
#     right_command: rt/robot/limb/right/joint_command
#     head_command: rt/robot/head/command_head_pan      # baxter_core_msgs/HeadPanCommand out
#     head_state: rt/robot/head/head_state              # baxter_core_msgs/HeadState in
#     robot_state: rt/robot/state                       # baxter_core_msgs/AssemblyState in

dds:                        # by default domain 0, cyclonedds-loopback.xml, robot_id baxter, status at 50 Hz
  security:                 # OMG DDS Security; see README "DDS Security". Off: any participant
    enabled: false          # on the domain reads status and sends commands
    # Required when enabled (relative to this file; each must exist):
    # identity_ca: security/identity_ca.pem            # CA that signs every identity
    # identity_certificate: security/valved_cert.pem   # this daemon's certificate
    # private_key: security/valved_key.pem
    # permissions_ca: security/permissions_ca.pem      # CA that signs the two documents below
    # governance: security/governance.p7s              # signed: openssl smime -sign -text
    # permissions: security/permissions.p7s
    # plugin_dir: /usr/lib/x86_64-linux-gnu/libddsc0debian   # default: found beside libddsc

rt:
  policy: try               # try: report what was refused and run; enforce: refuse to run
  cpu: 1                    # the control thread's CPU (-1: not pinned); the robot PC has two
  isolate: true             # with cpu >= 0: vision, status, DDS and backend threads kept off that CPU
  idle_poll: true           # with cpu >= 0: a SCHED_IDLE spinner keeps that CPU from halting
                            # between cycles (waking from a halt costs more than a cycle's work)
