# valved on a real Baxter over DDS (docs/dds-robot.md, README "Running on a real robot").
# Copy it beside the robot model and the Cyclone configuration (/etc/valved/ for the service) and
# edit it for the site, with etc/valved.yaml beside it: that file's values are the base, and only
# what differs from them is set here, each with why.

base: valved.yaml              # the tuned controller and procedure (without it: the built-in defaults)

control:
  robot_state_timeout_s: 0.06  # 3 control periods: a joint state older than that is robot_silent
                               # (the default 0.1 s suits the in-process simulator)

robot:
  model: robot/baxter.yaml     # replace with the robot's own calibration when there is one

backend:
  kind: dds                    # Baxter's joint states and commands over DDS, via its ROS 2 bridge
  scene: scenes/paper.yaml     # with kind dds: the plant's valve layout (panel and valve names)
  # topics: Baxter's by default (rt/robot/joint_states, rt/robot/limb/{left,right}/joint_command,
  # rt/robot/head/command_head_pan, rt/robot/head/head_state, rt/robot/state); set them here only
  # when the bridge remaps them.

# cameras: Baxter's head and hand cameras over DDS (sensor_msgs/Image on
# rt/cameras/{head,left_hand,right_hand}_camera/image, bgr8, rgb8 or mono8). The daemon asks for
# the two a step needs on cameras.request_topic; see README "Cameras over DDS".
cameras:
  head: {device: dds, topic: rt/cameras/head_camera/image}
  left_hand: {device: dds, topic: rt/cameras/left_hand_camera/image}
  right_hand: {device: dds, topic: rt/cameras/right_hand_camera/image}

dds:
  domain_id: 0                 # the bridge's ROS_DOMAIN_ID
  config: cyclonedds-loopback.xml  # the bridge on this PC; a site file (the robot network's
                                   # interface, unicast peers) when it runs elsewhere
  robot_id: baxter

rt:
  policy: enforce              # on the robot the control thread runs SCHED_FIFO with locked memory, or not at all
  cpu: 1                       # the robot PC has two cores: the control thread gets one
  isolate: true                # vision, status, DDS and backend threads kept off it
  idle_poll: true              # that CPU kept from halting between cycles
