<?xml version="1.0"?>
<!--
  Fujitsu HOAP-3: the right arm's 4 joints (shoulder pitch, roll, yaw; elbow), written for
  Attractor. No official URDF is public; the numbers come from the HOAP-3 manual as quoted
  by two public MATLAB models of the robot (the "HOAP3 body" distances "pag 6-5 of the
  manual", and hoap3_structure.m, which also gives the joint ranges, masses and torque
  limits):
    shoulder: 0.111 m to the side of the body's mid-plane (ARM_LINK1), 0.125 m above the
              waist (TORSO_LINK2 0.070 + CHEST_LINK2 0.055), straight above the waist origin;
    upper arm, shoulder to elbow: 0.111 m (ARM_LINK2);
    forearm, elbow to wrist: 0.171 m (ARM_LINK3);
    waist 0.305 m above the soles (legs 0.105 + 0.105 + 0.040, waist 0.055);
    joint ranges (right arm, degrees): shoulder pitch -91..151, roll -96..1, yaw -91..91,
              elbow -115..1;
    link masses: 0.210, 0.234, 0.1965, 0.216 kg; torque limit 3 N m (1.5 N m continuous).

  Approximations (ours):
  - The three shoulder axes meet in one point, as the MATLAB models have them.
  - Zero posture: the arm hangs straight down (the manual's zero; the MATLAB model's DH
    offset of -90 degrees on the shoulder pitch is not needed here). Axis signs: positive
    shoulder pitch raises the arm forward (the large side of -91..151), negative roll
    swings the right arm out sideways (-96..1), negative elbow flexes the forearm forward
    (-115..1), positive yaw turns the upper arm inward about its own axis.
  - The end effector is the wrist (0.171 m from the elbow); the HOAP-3's small 1-DOF
    clench beyond it is not modelled (the paper uses it only to hold the thin box).
  - Velocity limits are not published in these sources: 3.0 rad/s for every joint (an
    assumption, about what the HOAP's RC-servo-class actuators reach).
  - Inertias are those of solid cylinders of the stated masses (the manual's tensors are
    given in frames we do not reproduce); the body is a 0.1 x 0.2 x 0.25 m box of 3.26 kg
    (the manual's chest mass). The root link, hoap3_torso, sits at the waist origin:
    x forward, y left, z up.
-->
<robot name="hoap3_right_arm">
  <material name="white"><color rgba="0.92 0.92 0.95 1"/></material>
  <material name="blue"><color rgba="0.2 0.35 0.75 1"/></material>

  <link name="hoap3_torso">
    <visual>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <geometry><box size="0.1 0.2 0.25"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <geometry><box size="0.1 0.2 0.25"/></geometry>
    </collision>
    <inertial>
      <mass value="3.26"/>
      <origin xyz="0 0 0.095"/>
      <inertia ixx="0.02785" ixy="0" ixz="0" iyy="0.01970" iyz="0" izz="0.01359"/>
    </inertial>
  </link>

  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="hoap3_torso"/>
    <child link="r_shoulder_pitch_link"/>
    <origin xyz="0 -0.111 0.125" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5882496193148399" upper="2.6354471705114375" velocity="3.0" effort="3.0"/>
  </joint>

  <link name="r_shoulder_pitch_link">
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.022" length="0.04"/></geometry>
      <material name="blue"/>
    </visual>
    <inertial>
      <mass value="0.210"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="5.34e-05" ixy="0" ixz="0" iyy="5.08e-05" iyz="0" izz="5.34e-05"/>
    </inertial>
  </link>

  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_pitch_link"/>
    <child link="r_shoulder_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6755160819145565" upper="0.017453292519943295" velocity="3.0" effort="3.0"/>
  </joint>

  <!-- upper arm, 0.111 m, pointing down at zero posture -->
  <link name="r_shoulder_roll_link">
    <visual>
      <origin xyz="0 0 -0.0555" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.111"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0555" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.07"/></geometry>
    </collision>
    <inertial>
      <mass value="0.234"/>
      <origin xyz="0 0 -0.0555"/>
      <inertia ixx="2.64e-04" ixy="0" ixz="0" iyy="2.64e-04" iyz="0" izz="4.68e-05"/>
    </inertial>
  </link>

  <joint name="r_shoulder_yaw" type="revolute">
    <parent link="r_shoulder_roll_link"/>
    <child link="r_upper_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5882496193148399" upper="1.5882496193148399" velocity="3.0" effort="3.0"/>
  </joint>

  <link name="r_upper_arm_link">
    <visual>
      <origin xyz="0 0 -0.111" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.02" length="0.04"/></geometry>
      <material name="blue"/>
    </visual>
    <inertial>
      <mass value="0.1965"/>
      <origin xyz="0 0 -0.09"/>
      <inertia ixx="4.0e-05" ixy="0" ixz="0" iyy="4.0e-05" iyz="0" izz="3.9e-05"/>
    </inertial>
  </link>

  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm_link"/>
    <child link="r_forearm_link"/>
    <origin xyz="0 0 -0.111" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.007128639793479" upper="0.017453292519943295" velocity="3.0" effort="3.0"/>
  </joint>

  <!-- forearm, 0.171 m to the wrist -->
  <link name="r_forearm_link">
    <visual>
      <origin xyz="0 0 -0.0855" rpy="0 0 0"/>
      <geometry><cylinder radius="0.018" length="0.171"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.095" rpy="0 0 0"/>
      <geometry><cylinder radius="0.018" length="0.13"/></geometry>
    </collision>
    <inertial>
      <mass value="0.216"/>
      <origin xyz="0 0 -0.0855"/>
      <inertia ixx="5.44e-04" ixy="0" ixz="0" iyy="5.44e-04" iyz="0" izz="3.50e-05"/>
    </inertial>
  </link>

  <joint name="r_wrist_fixed" type="fixed">
    <parent link="r_forearm_link"/>
    <child link="r_hand"/>
    <origin xyz="0 0 -0.171" rpy="0 0 0"/>
  </joint>

  <link name="r_hand">
    <visual>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.03 0.04 0.04"/></geometry>
      <material name="blue"/>
    </visual>
    <inertial>
      <mass value="0.0001"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>
    </inertial>
  </link>
</robot>
