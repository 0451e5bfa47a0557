<?xml version="1.0"?>
<!-- safetrack test tree: a branching two-armed robot with a head.
     Torso children are written right arm, head, left arm (not alphabetical),
     so joint order (URDF depth-first, children in file order) differs from
     name order. Exercises branching, rpy joint origins, non-normalised axes,
     a prismatic wrist, fixed joints carrying masses, inertial origins with rpy
     and full inertia tensors. -->
<robot name="two_arm">
  <link name="world"/>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="12.0"/>
      <inertia ixx="0.4" iyy="0.5" izz="0.3" ixy="0.01" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="world_to_base" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0.1 -0.2 0.05" rpy="0 0 0.3"/>
  </joint>

  <link name="torso">
    <inertial>
      <origin xyz="0.02 -0.01 0.25" rpy="0.1 -0.2 0.3"/>
      <mass value="6.5"/>
      <inertia ixx="0.21" iyy="0.18" izz="0.09" ixy="0.012" ixz="-0.008" iyz="0.005"/>
    </inertial>
  </link>
  <joint name="waist" type="revolute">
    <parent link="base_link"/>
    <child link="torso"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="2" effort="100"/>
  </joint>

  <!-- right arm -->
  <link name="r_upper">
    <inertial>
      <origin xyz="0 -0.02 -0.15" rpy="0.3 0 -0.1"/>
      <mass value="2.2"/>
      <inertia ixx="0.031" iyy="0.029" izz="0.006" ixy="-0.001" ixz="0.0015" iyz="0.002"/>
    </inertial>
  </link>
  <joint name="r_shoulder" type="revolute">
    <parent link="torso"/>
    <child link="r_upper"/>
    <origin xyz="0.05 -0.25 0.45" rpy="0.4 0.1 -0.2"/>
    <axis xyz="0 1 0.3"/>
    <limit lower="-2.5" upper="2.5" velocity="3" effort="60"/>
  </joint>
  <link name="r_fore">
    <inertial>
      <origin xyz="0.01 0 -0.12" rpy="0 0.5 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.015" iyy="0.014" izz="0.003" ixy="0.0004" ixz="-0.0006" iyz="0.0003"/>
    </inertial>
  </link>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper"/>
    <child link="r_fore"/>
    <origin xyz="0 0 -0.3" rpy="0 -0.3 0.2"/>
    <axis xyz="1 0.2 0"/>
    <limit lower="-2" upper="2" velocity="3" effort="40"/>
  </joint>
  <link name="r_slider">
    <inertial>
      <origin xyz="0 0.01 -0.03" rpy="0.2 0.2 0.2"/>
      <mass value="0.6"/>
      <inertia ixx="0.0012" iyy="0.0011" izz="0.0008" ixy="0.0001" ixz="0.00005" iyz="-0.00008"/>
    </inertial>
  </link>
  <joint name="r_wrist_slide" type="prismatic">
    <parent link="r_fore"/>
    <child link="r_slider"/>
    <origin xyz="0 0 -0.25" rpy="0.1 0 0"/>
    <axis xyz="0.2 -0.1 -1"/>
    <limit lower="-0.1" upper="0.1" velocity="0.5" effort="200"/>
  </joint>
  <!-- a tool with mass behind a fixed joint: merged into r_slider -->
  <link name="r_tool">
    <inertial>
      <origin xyz="0.02 0 -0.04" rpy="0 0 0.7"/>
      <mass value="0.45"/>
      <inertia ixx="0.0009" iyy="0.0007" izz="0.0004" ixy="-0.00005" ixz="0.00002" iyz="0.00003"/>
    </inertial>
  </link>
  <joint name="r_tool_mount" type="fixed">
    <parent link="r_slider"/>
    <child link="r_tool"/>
    <origin xyz="0 0 -0.06" rpy="0.3 -0.4 1.2"/>
  </joint>
  <link name="r_tool_tip"/>
  <joint name="r_tool_tip_joint" type="fixed">
    <parent link="r_tool"/>
    <child link="r_tool_tip"/>
    <origin xyz="0 0 -0.08" rpy="0 0 0"/>
  </joint>

  <!-- head -->
  <link name="head">
    <inertial>
      <origin xyz="0.03 0 0.08" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.008" iyy="0.009" izz="0.006" ixy="0" ixz="0.0007" iyz="0"/>
    </inertial>
  </link>
  <joint name="neck" type="revolute">
    <parent link="torso"/>
    <child link="head"/>
    <origin xyz="0 0 0.55" rpy="0 0 0"/>
    <axis xyz="0 0.1 1"/>
    <limit lower="-1.5" upper="1.5" velocity="2" effort="10"/>
  </joint>

  <!-- left arm -->
  <link name="l_upper">
    <inertial>
      <origin xyz="0 0.02 -0.14" rpy="-0.3 0 0.1"/>
      <mass value="2.0"/>
      <inertia ixx="0.028" iyy="0.027" izz="0.0055" ixy="0.0009" ixz="-0.0012" iyz="-0.0018"/>
    </inertial>
  </link>
  <joint name="l_shoulder" type="revolute">
    <parent link="torso"/>
    <child link="l_upper"/>
    <origin xyz="0.05 0.25 0.45" rpy="-0.4 0.1 0.2"/>
    <axis xyz="0 -1 0.3"/>
    <limit lower="-2.5" upper="2.5" velocity="3" effort="60"/>
  </joint>
  <link name="l_fore">
    <inertial>
      <origin xyz="0.01 0 -0.12" rpy="0 -0.5 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.014" iyy="0.013" izz="0.0028" ixy="-0.0004" ixz="0.0005" iyz="0.0002"/>
    </inertial>
  </link>
  <joint name="l_elbow" type="revolute">
    <parent link="l_upper"/>
    <child link="l_fore"/>
    <origin xyz="0 0 -0.3" rpy="0 0.3 -0.2"/>
    <axis xyz="1 -0.2 0"/>
    <limit lower="-2" upper="2" velocity="3" effort="40"/>
  </joint>
  <link name="l_hand">
    <inertial>
      <origin xyz="0 0 -0.05" rpy="0.5 0.1 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.0015" iyy="0.0013" izz="0.0009" ixy="0.0001" ixz="-0.0001" iyz="0.00005"/>
    </inertial>
  </link>
  <joint name="l_wrist" type="revolute">
    <parent link="l_fore"/>
    <child link="l_hand"/>
    <origin xyz="0 0 -0.25" rpy="0.2 0.3 0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="4" effort="10"/>
  </joint>
</robot>
