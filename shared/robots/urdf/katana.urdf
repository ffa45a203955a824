<?xml version="1.0"?>
<!--
  Neuronics KATANA 6M180 (KATANA 300 series), written for Attractor.

  Source of the kinematics: the public ROS description uos/katana_driver,
  katana_description/urdf/katana_300_6m180.urdf.xacro (commit 3de45ca9, read via GitHub):
  joint origins, axes and position/velocity/effort limits below are its numbers ("all values
  from the katana manual": base height 0.2015 m, link lengths 0.19, 0.139, 0.1523 m, tool point
  0.1505 m beyond the wrist roll joint), with the xacro expressions evaluated (M_PI/2 =
  1.5707963267948966). Masses, centres of mass and inertia tensors are the ones that file
  computed from its meshes with MeshLab.

  Our choices (not in the source):
  - Geometry is primitive (cylinders and boxes of about the links' size) instead of the STL
    meshes, for visuals and collisions alike.
  - The gripper: the source models it as two revolute finger joints on one motor (motor 6);
    we keep both, the left one declared as a <mimic> of the right (PyBullet ignores <mimic>,
    so the simulator holds the left finger itself). The paper counts 5 arm joints + gripper
    = 6 DOF; the catalogue commands the 5 arm joints and holds the gripper (see catalogue.py).
  - The tool frame link and the gripper-link frames carry a 1e-4 kg placeholder inertia, as
    PyBullet gives a link without one 1 kg.
-->
<robot name="katana_300_6m180">
  <material name="grey"><color rgba="0.8 0.8 0.8 1"/></material>
  <material name="dark"><color rgba="0.25 0.25 0.28 1"/></material>

  <link name="katana_base_link">
    <visual>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
    </collision>
    <inertial>
      <mass value="1.4047990875"/>
      <origin xyz="-0.000327 0.000908 0.058457"/>
      <inertia ixx="0.003000703" ixy="0.000000864" ixz="-0.000011312" iyy="0.002974822" iyz="0.000036294" izz="0.001434739"/>
    </inertial>
  </link>

  <joint name="katana_motor1_pan_joint" type="revolute">
    <parent link="katana_base_link"/>
    <child link="katana_motor1_pan_link"/>
    <origin xyz="0 0 0.2015" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="1.5" lower="-3.025528" upper="2.891097" velocity="2.208932"/>
  </joint>

  <link name="katana_motor1_pan_link">
    <visual>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.04"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.04"/></geometry>
    </collision>
    <inertial>
      <mass value="0.74793301875"/>
      <origin xyz="-0.000410 -0.001285 -0.016774"/>
      <inertia ixx="0.001737241" ixy="0.000000421" ixz="0.000000650" iyy="0.000998782" iyz="0.000016114" izz="0.001349170"/>
    </inertial>
  </link>

  <joint name="katana_motor2_lift_joint" type="revolute">
    <parent link="katana_motor1_pan_link"/>
    <child link="katana_motor2_lift_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.6" lower="-0.135228" upper="2.168572" velocity="1.190799"/>
  </joint>

  <!-- upper arm: 0.19 m along its x axis -->
  <link name="katana_motor2_lift_link">
    <visual>
      <origin xyz="0.095 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.19"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.095 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.15"/></geometry>
    </collision>
    <inertial>
      <mass value="0.80174941875"/>
      <origin xyz="0.092420 0.005283 0.000172"/>
      <inertia ixx="0.000478252" ixy="0.000081166" ixz="0.000003961" iyy="0.004314636" iyz="0.000000332" izz="0.004625444"/>
    </inertial>
  </link>

  <joint name="katana_motor3_lift_joint" type="revolute">
    <parent link="katana_motor2_lift_link"/>
    <child link="katana_motor3_lift_link"/>
    <origin xyz="0.19 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.25" lower="-2.221804" upper="2.054223" velocity="1.190799"/>
  </joint>

  <!-- forearm: 0.139 m along its x axis -->
  <link name="katana_motor3_lift_link">
    <visual>
      <origin xyz="0.0695 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.022" length="0.139"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.0695 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.022" length="0.1"/></geometry>
    </collision>
    <inertial>
      <mass value="0.79241664375"/>
      <origin xyz="0.058036 0.008963 -0.000187"/>
      <inertia ixx="0.001156089" ixy="0.000112877" ixz="-0.000004398" iyy="0.002305646" iyz="-0.000000036" izz="0.003128648"/>
    </inertial>
  </link>

  <joint name="katana_motor4_lift_joint" type="revolute">
    <parent link="katana_motor3_lift_link"/>
    <child link="katana_motor4_lift_link"/>
    <origin xyz="0.139 0 0" rpy="3.141592653589793 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.1" lower="-2.033309" upper="1.876133" velocity="2.208932"/>
  </joint>

  <!-- wrist: 0.1523 m along its x axis -->
  <link name="katana_motor4_lift_link">
    <visual>
      <origin xyz="0.076 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.1523"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.076 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.11"/></geometry>
    </collision>
    <inertial>
      <mass value="0.69149323125"/>
      <origin xyz="0.050401 0.005807 0.000000"/>
      <inertia ixx="0.000765999" ixy="0.000045260" ixz="-0.000001210" iyy="0.001504115" iyz="0.000000147" izz="0.001887277"/>
    </inertial>
  </link>

  <joint name="katana_motor5_wrist_roll_joint" type="revolute">
    <parent link="katana_motor4_lift_link"/>
    <child link="katana_motor5_wrist_roll_link"/>
    <origin xyz="0.1523 0 0" rpy="1.5707963267948966 0 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.01" lower="-2.993240" upper="2.870985" velocity="2.208932"/>
  </joint>

  <!-- wrist roll: the gripper points along this link's -z -->
  <link name="katana_motor5_wrist_roll_link">
    <visual>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.03"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.03"/></geometry>
    </collision>
    <inertial>
      <mass value="0.25622555625"/>
      <origin xyz="-0.003140899 0.000013920 0.001680144"/>
      <inertia ixx="0.000120481" ixy="0.000000015" ixz="-0.000001089" iyy="0.000132130" iyz="-0.000000124" izz="0.000093522"/>
    </inertial>
  </link>

  <joint name="katana_gripper_joint" type="fixed">
    <parent link="katana_motor5_wrist_roll_link"/>
    <child link="katana_gripper_link"/>
    <origin xyz="0 0 -0.0323" rpy="0 1.5707963267948966 0"/>
  </joint>

  <!-- gripper body: its x axis points along the fingers -->
  <link name="katana_gripper_link">
    <visual>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.05 0.03"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.05 0.03"/></geometry>
    </collision>
    <inertial>
      <mass value="0.0552136183596"/>
      <origin xyz="-0.014379 -0.000000 0.000006"/>
      <inertia ixx="0.000011468" ixy="0.000000000" ixz="0.000000007" iyy="0.000013830" iyz="0.000000000" izz="0.000011290"/>
    </inertial>
  </link>

  <!-- the gripper (motor 6): both fingers close about their z axes -->
  <joint name="katana_r_finger_joint" type="revolute">
    <parent link="katana_gripper_link"/>
    <child link="katana_r_finger_link"/>
    <origin xyz="0.034 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.5" lower="-0.44" upper="0.30" velocity="0.718834"/>
  </joint>

  <link name="katana_r_finger_link">
    <visual>
      <origin xyz="0.04 0.012 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.008 0.02"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.04 0.012 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.008 0.02"/></geometry>
    </collision>
    <inertial>
      <mass value="0.0251722230462"/>
      <origin xyz="0.001784 0.025167 -0.001603"/>
      <inertia ixx="0.000005990" ixy="0.000008473" ixz="0.000001448" iyy="0.000019757" iyz="-0.000000996" izz="0.000023588"/>
    </inertial>
  </link>

  <joint name="katana_l_finger_joint" type="revolute">
    <parent link="katana_gripper_link"/>
    <child link="katana_l_finger_link"/>
    <origin xyz="0.034 0 0" rpy="3.141592653589793 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.5" lower="-0.44" upper="0.30" velocity="0.718834"/>
    <mimic joint="katana_r_finger_joint" multiplier="1" offset="0"/>
  </joint>

  <link name="katana_l_finger_link">
    <visual>
      <origin xyz="0.04 0.012 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.008 0.02"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.04 0.012 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.008 0.02"/></geometry>
    </collision>
    <inertial>
      <mass value="0.0251722230462"/>
      <origin xyz="0.001784 0.025167 -0.001603"/>
      <inertia ixx="0.000005990" ixy="0.000008473" ixz="0.000001448" iyy="0.000019757" iyz="-0.000000996" izz="0.000023588"/>
    </inertial>
  </link>

  <!-- the tool point the KNI's kinematics use: 0.1505 m beyond the wrist roll joint -->
  <joint name="katana_gripper_tool_frame_joint" type="fixed">
    <parent link="katana_motor5_wrist_roll_link"/>
    <child link="katana_gripper_tool_frame"/>
    <origin xyz="0 0 -0.1505" rpy="0 1.5707963267948966 0"/>
  </joint>

  <link name="katana_gripper_tool_frame">
    <inertial>
      <mass value="0.0001"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>
    </inertial>
  </link>
</robot>
