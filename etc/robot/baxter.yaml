# Rethink Baxter kinematic model used by valved (controller's nominal model and the simulator's
# true model before configured errors). Numbers are the nominal ones Rethink ships in
# baxter_description (baxter_base.urdf.xacro / baxter.urdf, unchanged since 2013).
# Conventions (URDF): T_parent_child(q) = Trans(xyz) * Rz(yaw)Ry(pitch)Rx(roll) * Rot(axis, q).
# Units: m, rad, rad/s, N*m. Frame 'base' == 'torso'.

arms:
  left:
    mount: {xyz: [0.024645, 0.219645, 0.118588], rpy: [0.0, 0.0, 0.7854]}
    joints:
      - {name: left_s0, xyz: [0.055695, 0.0, 0.011038], rpy: [0.0, 0.0, 0.0], axis: [0, 0, 1], lower: -1.70167993878, upper: 1.70167993878, velocity: 1.5, effort: 50.0}
      - {name: left_s1, xyz: [0.069, 0.0, 0.27035], rpy: [-1.57079632679, 0.0, 0.0], axis: [0, 0, 1], lower: -2.147, upper: 1.047, velocity: 1.5, effort: 50.0}
      - {name: left_e0, xyz: [0.102, 0.0, 0.0], rpy: [1.57079632679, 0.0, 1.57079632679], axis: [0, 0, 1], lower: -3.05417993878, upper: 3.05417993878, velocity: 1.5, effort: 50.0}
      - {name: left_e1, xyz: [0.069, 0.0, 0.26242], rpy: [-1.57079632679, -1.57079632679, 0.0], axis: [0, 0, 1], lower: -0.05, upper: 2.618, velocity: 1.5, effort: 50.0}
      - {name: left_w0, xyz: [0.10359, 0.0, 0.0], rpy: [1.57079632679, 0.0, 1.57079632679], axis: [0, 0, 1], lower: -3.059, upper: 3.059, velocity: 4.0, effort: 15.0}
      - {name: left_w1, xyz: [0.01, 0.0, 0.2707], rpy: [-1.57079632679, -1.57079632679, 0.0], axis: [0, 0, 1], lower: -1.57079632679, upper: 2.094, velocity: 4.0, effort: 15.0}
      - {name: left_w2, xyz: [0.115975, 0.0, 0.0], rpy: [1.57079632679, 0.0, 1.57079632679], axis: [0, 0, 1], lower: -3.059, upper: 3.059, velocity: 4.0, effort: 15.0}
    wrist_to_hand: {xyz: [0.0, 0.0, 0.11355], rpy: [0.0, 0.0, 0.0]}
    # Optical frame: z_cam = hand z (viewing direction), x_cam = -y_hand, y_cam = x_hand.
    hand_to_camera: {xyz: [0.03825, 0.012, 0.015355], rpy: [0.0, 0.0, -1.57079633]}
    # Electric gripper, extended narrow fingers (baxter_description default): endpoint 0.1577 m past the hand.
    hand_to_gripper: {xyz: [0.0, 0.0, 0.1577], rpy: [0.0, 0.0, 0.0]}
  right:
    mount: {xyz: [0.024645, -0.219645, 0.118588], rpy: [0.0, 0.0, -0.7854]}
    joints:
      - {name: right_s0, xyz: [0.055695, 0.0, 0.011038], rpy: [0.0, 0.0, 0.0], axis: [0, 0, 1], lower: -1.70167993878, upper: 1.70167993878, velocity: 1.5, effort: 50.0}
      - {name: right_s1, xyz: [0.069, 0.0, 0.27035], rpy: [-1.57079632679, 0.0, 0.0], axis: [0, 0, 1], lower: -2.147, upper: 1.047, velocity: 1.5, effort: 50.0}
      - {name: right_e0, xyz: [0.102, 0.0, 0.0], rpy: [1.57079632679, 0.0, 1.57079632679], axis: [0, 0, 1], lower: -3.05417993878, upper: 3.05417993878, velocity: 1.5, effort: 50.0}
      - {name: right_e1, xyz: [0.069, 0.0, 0.26242], rpy: [-1.57079632679, -1.57079632679, 0.0], axis: [0, 0, 1], lower: -0.05, upper: 2.618, velocity: 1.5, effort: 50.0}
      - {name: right_w0, xyz: [0.10359, 0.0, 0.0], rpy: [1.57079632679, 0.0, 1.57079632679], axis: [0, 0, 1], lower: -3.059, upper: 3.059, velocity: 4.0, effort: 15.0}
      - {name: right_w1, xyz: [0.01, 0.0, 0.2707], rpy: [-1.57079632679, -1.57079632679, 0.0], axis: [0, 0, 1], lower: -1.57079632679, upper: 2.094, velocity: 4.0, effort: 15.0}
      - {name: right_w2, xyz: [0.115975, 0.0, 0.0], rpy: [1.57079632679, 0.0, 1.57079632679], axis: [0, 0, 1], lower: -3.059, upper: 3.059, velocity: 4.0, effort: 15.0}
    wrist_to_hand: {xyz: [0.0, 0.0, 0.11355], rpy: [0.0, 0.0, 0.0]}
    # Optical frame: z_cam = hand z (viewing direction), x_cam = -y_hand, y_cam = x_hand.
    hand_to_camera: {xyz: [0.03825, 0.012, 0.015355], rpy: [0.0, 0.0, -1.57079633]}
    # Electric gripper, extended narrow fingers (baxter_description default): endpoint 0.1577 m past the hand.
    hand_to_gripper: {xyz: [0.0, 0.0, 0.1577], rpy: [0.0, 0.0, 0.0]}

head:
  pan: {xyz: [0.06, 0.0, 0.686], rpy: [0.0, 0.0, 0.0], axis: [0, 0, 1], lower: -1.3963, upper: 1.3963, velocity: 1.0}
  # Optical frame; looks along the head's +x, pitched 10.3 deg down.
  head_to_camera: {xyz: [0.12839, 0.0, 0.06368], rpy: [1.75057, 0.0, 1.57079632679]}

gripper:
  finger_thickness: 0.012   # paper sec. 5.1
  finger_width: 0.01725     # narrow fingers: half-gap of the closed fingertips

neutral: [0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]   # baxter_interface move_to_neutral()
