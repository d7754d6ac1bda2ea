# The bundled mobile manipulator: MiR100 base, UR10 arm, RG6-like gripper holding a payload box.
# Frames: base_link is the centre of the base on the floor, x forward, z up (REP-103). SI units, radians.
name: mir100_ur10_rg6
urdf: mir100_ur10_rg6.urdf
ee_link: rg6_tcp

# MiR100 outline (0.90 x 0.586 m), counter-clockwise vertices in base_link.
footprint:
  - [0.45, 0.293]
  - [-0.45, 0.293]
  - [-0.45, -0.293]
  - [0.45, -0.293]

drive:
  wheel_radius: 0.0625
  wheel_separation: 0.4452
  left_wheel_joint: left_wheel_joint
  right_wheel_joint: right_wheel_joint
  wheel_torque_limit: 20.0        # N·m per drive wheel

limits:
  max_vel_x: 1.0
  min_vel_x: -0.3
  max_vel_theta: 1.5
  acc_lim_x: 2.0
  acc_lim_theta: 2.5
  decel_lim_x: -2.0

arm:
  joints: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
  mount: {xyz: [0.15, 0.0, 0.352], rpy: [0.0, 0.0, 0.0]}   # UR10 base (DH frame 0) on the base's top plate
  dh:                                                       # standard UR10 Denavit-Hartenberg parameters
    d: [0.1273, 0.0, 0.0, 0.163941, 0.1157, 0.0922]
    a: [0.0, -0.612, -0.5723, 0.0, 0.0, 0.0]
    alpha: [1.5707963267948966, 0.0, 0.0, 1.5707963267948966, -1.5707963267948966, 0.0]
  tool: {xyz: [0.0, 0.0, 0.2], rpy: [0.0, 0.0, 0.0]}        # rg6_tcp in the flange frame
  # Folded, elbow up, gripper pointing down: the load rides 0.70 m above the floor, 0.30 m ahead of the
  # base centre, and every joint stays inside the footprint.
  transport_pose: [3.141593, -2.5596, 2.2468, -1.2597, -1.570796, 0.0]
  velocity_limits: [2.094, 2.094, 3.142, 3.142, 3.142, 3.142]   # rad/s
  torque_limits: [330.0, 330.0, 150.0, 56.0, 56.0, 56.0]         # N·m

payload:
  mass: 5.0          # kg, the box between the gripper fingers; 0 removes it

# The MiR100's two safety scanners, at the front-left and rear-right corners.
lasers:
  - name: front_laser
    mount: [0.4288, 0.2358, 0.7853981633974483]     # x, y (m), yaw (rad) in base_link
    height: 0.1914
    fov: 4.71238898038469                           # 270 deg
    resolution: 0.008726646259971648                # 0.5 deg
    range_min: 0.05
    range_max: 29.0
    noise_std: 0.01
  - name: back_laser
    mount: [-0.4288, -0.2358, -2.356194490192345]
    height: 0.1914
    fov: 4.71238898038469
    resolution: 0.008726646259971648
    range_min: 0.05
    range_max: 29.0
    noise_std: 0.01

# Names the pybullet simulator needs beyond the URDF joints above.
pybullet:
  payload_link: payload_link
