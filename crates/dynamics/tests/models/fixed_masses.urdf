<?xml version="1.0"?>
<!-- safetrack test tree: masses carried by fixed joints. Fixed children with mass
     (also chains of two fixed joints, and a fixed child of the root), a moving
     joint whose parent link hangs behind a fixed joint, a branch that splits at a
     fixed-mounted link, massless links, inertial origins with rpy and full
     inertia tensors. -->
<robot name="fixed_masses">
  <link name="root">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="root_plate">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="root_plate_fixed" type="fixed">
    <parent link="root"/>
    <child link="root_plate"/>
    <origin xyz="0 0 0.1" rpy="0.1 0.2 0.3"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.1 0.01 0.02" rpy="0.3 0.2 0.1"/>
      <mass value="3.2"/>
      <inertia ixx="0.012" iyy="0.035" izz="0.033" ixy="0.002" ixz="-0.001" iyz="0.0015"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="root_plate"/>
    <child link="link1"/>
    <origin xyz="0.05 0 0.08" rpy="0 0 0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="2" effort="100"/>
  </joint>

  <!-- two fixed joints in a row, each link with mass, both merged into link1 -->
  <link name="link1_motor">
    <inertial>
      <origin xyz="0 0.02 -0.01" rpy="0.5 -0.5 0.5"/>
      <mass value="0.8"/>
      <inertia ixx="0.0011" iyy="0.0009" izz="0.0006" ixy="0.0001" ixz="-0.00005" iyz="0.00007"/>
    </inertial>
  </link>
  <joint name="link1_motor_fixed" type="fixed">
    <parent link="link1"/>
    <child link="link1_motor"/>
    <origin xyz="0.2 0 0.03" rpy="0.2 0.4 -0.6"/>
  </joint>
  <link name="link1_flange">
    <inertial>
      <origin xyz="0.01 0 0.02" rpy="0 0.3 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0005" iyy="0.0004" izz="0.0003" ixy="-0.00002" ixz="0.00003" iyz="0.00001"/>
    </inertial>
  </link>
  <joint name="link1_flange_fixed" type="fixed">
    <parent link="link1_motor"/>
    <child link="link1_flange"/>
    <origin xyz="0.05 0.01 0" rpy="-0.3 0.1 0.9"/>
  </joint>

  <!-- j2 hangs off the fixed-mounted flange -->
  <link name="link2">
    <inertial>
      <origin xyz="0.12 0 0" rpy="-0.2 0.1 0.4"/>
      <mass value="2.1"/>
      <inertia ixx="0.006" iyy="0.021" izz="0.02" ixy="-0.001" ixz="0.0008" iyz="-0.0005"/>
    </inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="link1_flange"/>
    <child link="link2"/>
    <origin xyz="0.03 0 0.02" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-2.5" upper="2.5" velocity="2" effort="60"/>
  </joint>

  <!-- a massless fixed link where the tree branches -->
  <link name="link2_hub"/>
  <joint name="link2_hub_fixed" type="fixed">
    <parent link="link2"/>
    <child link="link2_hub"/>
    <origin xyz="0.25 0 0" rpy="0 0 -0.5"/>
  </joint>

  <link name="finger_a">
    <inertial>
      <origin xyz="0.04 0 0" rpy="0 0 0.2"/>
      <mass value="0.3"/>
      <inertia ixx="0.0001" iyy="0.0003" izz="0.0003" ixy="0.00001" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="j3a" type="prismatic">
    <parent link="link2_hub"/>
    <child link="finger_a"/>
    <origin xyz="0 0.03 0" rpy="0 0 0.1"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.04" upper="0.04" velocity="0.2" effort="50"/>
  </joint>
  <link name="finger_a_pad">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0.4 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.00002" iyy="0.00003" izz="0.00002" ixy="0.000001" ixz="0" iyz="0.000002"/>
    </inertial>
  </link>
  <joint name="finger_a_pad_fixed" type="fixed">
    <parent link="finger_a"/>
    <child link="finger_a_pad"/>
    <origin xyz="0.08 0 0" rpy="0 0.6 0"/>
  </joint>

  <link name="finger_b">
    <inertial>
      <origin xyz="0.04 0 0" rpy="0 0 -0.2"/>
      <mass value="0.35"/>
      <inertia ixx="0.0001" iyy="0.0003" izz="0.0003" ixy="-0.00001" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="j3b" type="revolute">
    <parent link="link2_hub"/>
    <child link="finger_b"/>
    <origin xyz="0 -0.03 0" rpy="0.2 0 -0.1"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1" upper="1" velocity="2" effort="5"/>
  </joint>
  <link name="tcp"/>
  <joint name="tcp_fixed" type="fixed">
    <parent link="finger_b"/>
    <child link="tcp"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
  </joint>
</robot>
