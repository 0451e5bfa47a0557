<?xml version="1.0"?>
<!-- safetrack test tree: a serial chain mixing prismatic and revolute joints about
     unusual, non-normalised axes, with rpy joint origins and a continuous joint
     (the oracle script turns it into an unlimited revolute joint for Pinocchio). -->
<robot name="prismatic_axes">
  <link name="ground"/>
  <link name="carriage">
    <inertial>
      <origin xyz="0.05 0.02 -0.01" rpy="0.2 0.1 -0.3"/>
      <mass value="4.0"/>
      <inertia ixx="0.05" iyy="0.04" izz="0.03" ixy="0.004" ixz="-0.003" iyz="0.002"/>
    </inertial>
  </link>
  <joint name="slide_a" type="prismatic">
    <parent link="ground"/>
    <child link="carriage"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.5"/>
    <axis xyz="0.3 -1 2"/>
    <limit lower="-0.5" upper="0.5" velocity="1" effort="500"/>
  </joint>
  <link name="arm1">
    <inertial>
      <origin xyz="0.12 0 0.03" rpy="-0.4 0.3 0.2"/>
      <mass value="2.5"/>
      <inertia ixx="0.011" iyy="0.025" izz="0.022" ixy="-0.0015" ixz="0.001" iyz="0.0008"/>
    </inertial>
  </link>
  <joint name="turn_b" type="revolute">
    <parent link="carriage"/>
    <child link="arm1"/>
    <origin xyz="0 0.1 0.05" rpy="1.2 0 -0.7"/>
    <axis xyz="1 1 0"/>
    <limit lower="-3.1" upper="3.1" velocity="2" effort="50"/>
  </joint>
  <link name="ram">
    <inertial>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.004" iyy="0.0045" izz="0.001" ixy="0.0002" ixz="0.0001" iyz="-0.0003"/>
    </inertial>
  </link>
  <joint name="slide_c" type="prismatic">
    <parent link="arm1"/>
    <child link="ram"/>
    <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-0.2" upper="0.2" velocity="1" effort="300"/>
  </joint>
  <link name="arm2">
    <inertial>
      <origin xyz="0.03 -0.04 0.1" rpy="0.7 -0.6 0.5"/>
      <mass value="0.9"/>
      <inertia ixx="0.0032" iyy="0.0029" izz="0.0015" ixy="-0.0003" ixz="0.0002" iyz="0.00025"/>
    </inertial>
  </link>
  <joint name="turn_d" type="revolute">
    <parent link="ram"/>
    <child link="arm2"/>
    <origin xyz="0 0.03 -0.15" rpy="-0.5 0.25 2.0"/>
    <axis xyz="-0.2 0.5 0.7"/>
    <limit lower="-2" upper="2" velocity="3" effort="20"/>
  </joint>
  <link name="spinner">
    <inertial>
      <origin xyz="0.01 0.02 0.03" rpy="0.1 0.2 0.3"/>
      <mass value="0.4"/>
      <inertia ixx="0.0006" iyy="0.0005" izz="0.0004" ixy="0.00003" ixz="-0.00002" iyz="0.00001"/>
    </inertial>
  </link>
  <joint name="spin_e" type="continuous">
    <parent link="arm2"/>
    <child link="spinner"/>
    <origin xyz="0.02 -0.01 0.2" rpy="0 -0.8 0.3"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="slider_f">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0002" iyy="0.0002" izz="0.0001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="slide_f" type="prismatic">
    <parent link="spinner"/>
    <child link="slider_f"/>
    <origin xyz="0 0.05 0" rpy="0 0 0"/>
    <axis xyz="-1 -2 0.5"/>
    <limit lower="-0.05" upper="0.05" velocity="0.5" effort="100"/>
  </joint>
</robot>
