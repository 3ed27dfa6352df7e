# make demo-dds: valved with backend.kind dds and valve-simbot as the robot, both on this file.
# etc/valved.yaml's values (base), the same controller and procedure as make demo; only what
# differs from them is set here, each with why.

base: valved.yaml         # the tuned file, not the built-in defaults: without it this demo ran
                          # another controller (line_kp 0.8, no speed floor, other looking and
                          # park poses) than the in-process demo it is compared with

control:
  robot_state_timeout_s: 0.25  # two processes on a shared machine: a 0.1 s stall of a normal-
                               # priority DDS thread is not a robot fault here (a robot: 0.06,
                               # etc/valved-baxter.yaml)

backend:
  kind: dds               # the robot is valve-simbot, over DDS on loopback
  scene: scenes/paper.yaml  # the simbot's world and, for the daemon, the valve layout

cameras:                  # Baxter's cameras as valve-simbot serves them: sensor_msgs Image_ over DDS
  head: {device: dds}
  left_hand: {device: dds}
  right_hand: {device: dds}

dds:
  robot_id: demo-dds      # not the default, so a demo beside another daemon does not mix with it
