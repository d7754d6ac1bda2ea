<?xml version="1.0"?>
<!-- MiR100 mobile base with a UR10 arm and an RG6-like gripper holding a payload, from primitives.
     base_link: centre of the base on the floor, x forward, z up. The arm links follow the standard
     UR10 Denavit-Hartenberg model: the child link of joint i is DH frame i-1 turned by theta_i, and
     joint i+1 sits at (a_i, 0, d_i) rotated by alpha_i about x. Masses in kg, lengths in m. -->
<robot name="mir100_ur10_rg6">
  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <material name="dark"><color rgba="0.15 0.15 0.15 1"/></material>
  <material name="blue"><color rgba="0.25 0.45 0.75 1"/></material>
  <material name="yellow"><color rgba="0.95 0.75 0.1 1"/></material>
  <material name="white"><color rgba="0.9 0.9 0.9 1"/></material>
  <material name="orange"><color rgba="0.9 0.45 0.1 1"/></material>
  <!-- MiR100 chassis (0.90 x 0.586 m, top at 0.352 m); yellow marks are the two safety scanners -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.202" rpy="0 0 0"/>
      <mass value="72.5"/>
      <inertia ixx="2.61843" ixy="0" ixz="0" iyy="5.4375" iyz="0" izz="6.96843"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.202" rpy="0 0 0"/>
      <geometry><box size="0.9 0.586 0.3"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.4288 0.2358 0.1914" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.08"/></geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin xyz="-0.4288 -0.2358 0.1914" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.08"/></geometry>
      <material name="yellow"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.202" rpy="0 0 0"/>
      <geometry><box size="0.9 0.586 0.3"/></geometry>
    </collision>
  </link>
  <!-- left drive wheel (sphere collision for one clean floor contact) -->
  <link name="left_wheel_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.00166484" ixy="0" ixz="0" iyy="0.00292969" iyz="0" izz="0.00166484"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.0625" length="0.04"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0625"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="1"/>
      <rolling_friction value="0"/>
      <spinning_friction value="0"/>
    </contact>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel_link"/>
    <origin xyz="0 0.2226 0.0625" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <!-- right drive wheel (sphere collision for one clean floor contact) -->
  <link name="right_wheel_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.00166484" ixy="0" ixz="0" iyy="0.00292969" iyz="0" izz="0.00166484"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.0625" length="0.04"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0625"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="1"/>
      <rolling_friction value="0"/>
      <spinning_friction value="0"/>
    </contact>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel_link"/>
    <origin xyz="0 -0.2226 0.0625" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <!-- caster: frictionless so the base turns freely, sprung so the drive wheels keep their load -->
  <link name="caster_front_left_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.375"/>
      <inertia ixx="0.00024" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="0"/>
      <rolling_friction value="0"/>
      <spinning_friction value="0"/>
      <stiffness value="100000"/>
      <damping value="3000"/>
    </contact>
  </link>
  <joint name="caster_front_left_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_front_left_link"/>
    <origin xyz="0.36 0.21 0.04" rpy="0 0 0"/>
  </joint>
  <!-- caster: frictionless so the base turns freely, sprung so the drive wheels keep their load -->
  <link name="caster_front_right_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.375"/>
      <inertia ixx="0.00024" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="0"/>
      <rolling_friction value="0"/>
      <spinning_friction value="0"/>
      <stiffness value="100000"/>
      <damping value="3000"/>
    </contact>
  </link>
  <joint name="caster_front_right_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_front_right_link"/>
    <origin xyz="0.36 -0.21 0.04" rpy="0 0 0"/>
  </joint>
  <!-- caster: frictionless so the base turns freely, sprung so the drive wheels keep their load -->
  <link name="caster_back_left_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.375"/>
      <inertia ixx="0.00024" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="0"/>
      <rolling_friction value="0"/>
      <spinning_friction value="0"/>
      <stiffness value="100000"/>
      <damping value="3000"/>
    </contact>
  </link>
  <joint name="caster_back_left_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_back_left_link"/>
    <origin xyz="-0.36 0.21 0.04" rpy="0 0 0"/>
  </joint>
  <!-- caster: frictionless so the base turns freely, sprung so the drive wheels keep their load -->
  <link name="caster_back_right_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.375"/>
      <inertia ixx="0.00024" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="0"/>
      <rolling_friction value="0"/>
      <spinning_friction value="0"/>
      <stiffness value="100000"/>
      <damping value="3000"/>
    </contact>
  </link>
  <joint name="caster_back_right_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_back_right_link"/>
    <origin xyz="-0.36 -0.21 0.04" rpy="0 0 0"/>
  </joint>
  <!-- UR10 base: DH frame 0 -->
  <link name="ur_base_link">
    <inertial>
      <origin xyz="0 0 0.019" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.00858133" ixy="0" ixz="0" iyy="0.00858133" iyz="0" izz="0.0162"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.019" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.038"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.019" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.038"/></geometry>
    </collision>
  </link>
  <joint name="ur_mount_joint" type="fixed">
    <parent link="base_link"/>
    <child link="ur_base_link"/>
    <origin xyz="0.15 0 0.352" rpy="0 0 0"/>
  </joint>
  <!-- DH link 1: a=0, d=0.1273, alpha=1.5708 -->
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 0.06365" rpy="0 0 0"/>
      <mass value="7.778"/>
      <inertia ixx="0.0214415" ixy="0" ixz="0" iyy="0.0214415" iyz="0" izz="0.0218756"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.06365" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.1273"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.06365" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.1273"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="ur_base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28319" upper="6.28319" effort="330" velocity="2.094"/>
  </joint>
  <!-- DH link 2: a=-0.612, d=0, alpha=0 -->
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.306 0 0" rpy="0 1.5708 0"/>
      <mass value="12.93"/>
      <inertia ixx="0.415208" ixy="0" ixz="0" iyy="0.415208" iyz="0" izz="0.023274"/>
    </inertial>
    <visual>
      <origin xyz="-0.306 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.06" length="0.612"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="-0.306 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.06" length="0.612"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.1273" rpy="1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28319" upper="6.28319" effort="330" velocity="2.094"/>
  </joint>
  <!-- DH link 3: a=-0.5723, d=0, alpha=0 -->
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.28615 0 0" rpy="0 1.5708 0"/>
      <mass value="3.87"/>
      <inertia ixx="0.108046" ixy="0" ixz="0" iyy="0.108046" iyz="0" izz="0.0048375"/>
    </inertial>
    <visual>
      <origin xyz="-0.28615 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.05" length="0.5723"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="-0.28615 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.05" length="0.5723"/></geometry>
    </collision>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.612 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="150" velocity="3.142"/>
  </joint>
  <!-- DH link 4: a=0, d=0.163941, alpha=1.5708 -->
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 0 0.0819705" rpy="0 0 0"/>
      <mass value="1.96"/>
      <inertia ixx="0.0053821" ixy="0" ixz="0" iyy="0.0053821" iyz="0" izz="0.0019845"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0819705" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.163941"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0819705" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.163941"/></geometry>
    </collision>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.5723 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28319" upper="6.28319" effort="56" velocity="3.142"/>
  </joint>
  <!-- DH link 5: a=0, d=0.1157, alpha=-1.5708 -->
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0 0.05785" rpy="0 0 0"/>
      <mass value="1.96"/>
      <inertia ixx="0.00317871" ixy="0" ixz="0" iyy="0.00317871" iyz="0" izz="0.0019845"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05785" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1157"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.05785" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1157"/></geometry>
    </collision>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.163941" rpy="1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28319" upper="6.28319" effort="56" velocity="3.142"/>
  </joint>
  <!-- DH link 6: a=0, d=0.0922, alpha=0 -->
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 0.0461" rpy="0 0 0"/>
      <mass value="0.202"/>
      <inertia ixx="0.000223897" ixy="0" ixz="0" iyy="0.000223897" iyz="0" izz="0.0001616"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0461" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.0922"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0461" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.0922"/></geometry>
    </collision>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.1157" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28319" upper="6.28319" effort="56" velocity="3.142"/>
  </joint>
  <!-- flange: DH frame 6 -->
  <link name="flange">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0.0922" rpy="0 0 0"/>
  </joint>
  <!-- RG6-like gripper body -->
  <link name="rg6_body_link">
    <inertial>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <mass value="1.1"/>
      <inertia ixx="0.00297917" ixy="0" ixz="0" iyy="0.00251167" iyz="0" izz="0.00136583"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><box size="0.07 0.1 0.15"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><box size="0.07 0.1 0.15"/></geometry>
    </collision>
  </link>
  <joint name="rg6_mount_joint" type="fixed">
    <parent link="flange"/>
    <child link="rg6_body_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="rg6_finger_left_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.075"/>
      <inertia ixx="4.14063e-05" ixy="0" ixz="0" iyy="4.25e-05" iyz="0" izz="3.90625e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.015 0.08"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.015 0.08"/></geometry>
    </collision>
  </link>
  <joint name="rg6_finger_left_joint" type="fixed">
    <parent link="rg6_body_link"/>
    <child link="rg6_finger_left_link"/>
    <origin xyz="0 0.0575 0.19" rpy="0 0 0"/>
  </joint>
  <link name="rg6_finger_right_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.075"/>
      <inertia ixx="4.14063e-05" ixy="0" ixz="0" iyy="4.25e-05" iyz="0" izz="3.90625e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.015 0.08"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.015 0.08"/></geometry>
    </collision>
  </link>
  <joint name="rg6_finger_right_joint" type="fixed">
    <parent link="rg6_body_link"/>
    <child link="rg6_finger_right_link"/>
    <origin xyz="0 -0.0575 0.19" rpy="0 0 0"/>
  </joint>
  <!-- tool centre point between the fingers: the end-effector frame -->
  <link name="rg6_tcp">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="rg6_tcp_joint" type="fixed">
    <parent link="flange"/>
    <child link="rg6_tcp"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
  </joint>
  <!-- payload box held at the TCP (mass set by the simulator; 0 removes it) -->
  <link name="payload_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.00833333" ixy="0" ixz="0" iyy="0.00833333" iyz="0" izz="0.00833333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
    </collision>
  </link>
  <joint name="payload_joint" type="fixed">
    <parent link="rg6_tcp"/>
    <child link="payload_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
