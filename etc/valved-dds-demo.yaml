# make demo-dds: valved with backend.kind dds and valve-simbot as the robot, both on this file.
# Only what differs from etc/valved.yaml's defaults, each with why.

control:
  robot_state_timeout_s: 0.25  # two processes on a shared machine: a 0.1 s stall of a normal-
                               # priority DDS thread is not a robot fault here (a robot: 0.06,
                               # etc/valved-baxter.yaml)

robot:
  model: robot/baxter.yaml

backend:
  kind: dds               # the robot is valve-simbot, over DDS on loopback
  scene: scenes/paper.yaml  # the simbot's world and, for the daemon, the valve layout

cameras:                  # Baxter's cameras as valve-simbot serves them: sensor_msgs Image_ over DDS
  head: {device: dds}
  left_hand: {device: dds}
  right_hand: {device: dds}

dds:
  robot_id: demo-dds      # not the default, so a demo beside another daemon does not mix with it

rt:
  cpu: 1                  # as etc/valved.yaml: the control thread's own CPU
  idle_poll: true
