<?xml version="1.0"?>
<!--
  safetrack's Sawyer: the description embedded in the binary as `builtin:sawyer`.

  The kinematic and inertial figures (joint frames, axes, position/velocity/effort
  limits, link masses, centres of mass and inertia tensors) are those of Rethink
  Robotics' published Sawyer description (Apache License 2.0). This file is written
  for safetrack: the geometry is simplified to primitive shapes (cylinders, boxes,
  spheres) in place of the STL meshes, so it needs no mesh files.

  Link names, joint names and types, and the order of links and of joints follow the
  published description, so that joint order (URDF depth-first, children in file
  order) and every frame are the same. Removing the `head` body (and with it `screen`
  and `head_camera`) leaves the 7-DOF arm right_j0 ... right_j6.

  Helper links right_hand, right_l1_2, right_l2_2 and right_l4_2: the published
  figures (mass 1e-8 kg, all six inertia entries 1e-8 kg·m²) are no rigid body's
  inertia (principal moments 3e-8, 0, 0 break the triangle inequality), which the
  loader warns about. Here they have ixx = iyy = izz = 1e-8 kg·m² and no products of
  inertia (like the torso's helper links), and the products they lost, 1e-8 kg·m²
  each (rotated into the parent's frame for right_hand, whose joint turns 90° about
  z), are added to the link each one is fixed to: right_l1, right_l2, right_l4 and
  right_l6 have ixy, ixz and iyz 1e-8 off the published figures (right_l6's diagonal
  also moves by 7e-15, as the joint's 1.570796 rad is not exactly 90°). Fixed links are
  merged into the body they ride on, and a tensor moved between two links about their
  own centres of mass changes neither the body's mass nor its centre of mass, so the
  merged bodies, and all the dynamics, are the published ones (to rounding).

  Colours: red arm links, dark grey joint housings, base and pedestal.
-->
<robot name="sawyer">

  <!-- ===================== Base, pedestal and torso ======================
       The world frame `base` sits on top of the pedestal; the floor is about
       0.915 m below it. -->

  <link name="base"/>

  <link name="torso">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" iyy="1e-08" izz="1e-08" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>

  <link name="pedestal">
    <inertial>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <mass value="60.86397744"/>
      <inertia ixx="5.0635929" iyy="6.08689388" izz="4.96191932"
               ixy="0.00103417" ixz="0.80199628" iyz="0.00105311"/>
    </inertial>
    <!-- mounting plate under the arm -->
    <visual>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.16" length="0.05"/></geometry>
      <material name="pedestal_grey"><color rgba="0.30 0.30 0.32 1"/></material>
    </visual>
    <!-- column -->
    <visual>
      <origin xyz="0 0 -0.45" rpy="0 0 0"/>
      <geometry><cylinder radius="0.12" length="0.80"/></geometry>
      <material name="pedestal_grey"><color rgba="0.30 0.30 0.32 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 -0.45" rpy="0 0 0"/>
      <geometry><cylinder radius="0.16" length="0.90"/></geometry>
    </collision>
  </link>

  <link name="controller_box">
    <visual>
      <origin xyz="-0.32 0 -0.565" rpy="0 0 0"/>
      <geometry><box size="0.20 0.38 0.50"/></geometry>
      <material name="base_grey"><color rgba="0.18 0.18 0.20 1"/></material>
    </visual>
    <collision>
      <origin xyz="-0.32 0 -0.565" rpy="0 0 0"/>
      <geometry><box size="0.20 0.38 0.50"/></geometry>
    </collision>
  </link>

  <joint name="controller_box_fixed" type="fixed">
    <parent link="base"/>
    <child link="controller_box"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="pedestal_feet">
    <visual>
      <origin xyz="-0.12 0 -0.865" rpy="0 0 0"/>
      <geometry><box size="0.76 0.68 0.10"/></geometry>
      <material name="pedestal_grey"><color rgba="0.30 0.30 0.32 1"/></material>
    </visual>
    <collision>
      <origin xyz="-0.12 0 -0.865" rpy="0 0 0"/>
      <geometry><box size="0.76 0.68 0.10"/></geometry>
    </collision>
  </link>

  <joint name="pedestal_feet_fixed" type="fixed">
    <parent link="base"/>
    <child link="pedestal_feet"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="pedestal_fixed" type="fixed">
    <parent link="base"/>
    <child link="pedestal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="right_arm_mount" type="fixed">
    <parent link="base"/>
    <child link="right_arm_base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="torso_t0" type="fixed">
    <parent link="base"/>
    <child link="torso"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- ============================ Arm links ============================== -->

  <!-- Arm base: the housing of joint j0, fixed to the pedestal. -->
  <link name="right_arm_base_link">
    <inertial>
      <origin xyz="-0.0006241 -2.8025e-05 0.065404" rpy="0 0 0"/>
      <mass value="2.0687"/>
      <inertia ixx="0.0067599" iyy="0.0067877" izz="0.0074031"
               ixy="-4.2024e-05" ixz="-6.1904e-07" iyz="1.5888e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.08"/></geometry>
      <material name="base_grey"><color rgba="0.18 0.18 0.20 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.08"/></geometry>
    </collision>
  </link>

  <!-- Shoulder: turns about the vertical axis j0; carries j1 off-centre. -->
  <link name="right_l0">
    <inertial>
      <origin xyz="0.024366 0.010969 0.14363" rpy="0 0 0"/>
      <mass value="5.3213"/>
      <inertia ixx="0.053314" iyy="0.057902" izz="0.023659"
               ixy="0.0047093" ixz="0.011734" iyz="0.0080179"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.26"/></geometry>
      <material name="arm_red"><color rgba="0.72 0.09 0.09 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.05 0.02 0.237" rpy="0 0 0"/>
      <geometry><box size="0.12 0.10 0.12"/></geometry>
      <material name="arm_red"><color rgba="0.72 0.09 0.09 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.03 0 0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.30"/></geometry>
    </collision>
  </link>

  <joint name="right_j0" type="revolute">
    <parent link="right_arm_base_link"/>
    <child link="right_l0"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0503" upper="3.0503" velocity="1.74" effort="80.0"/>
  </joint>

  <!-- Head (pan joint on top of the shoulder): removed in the scenario. -->
  <link name="head">
    <inertial>
      <origin xyz="0.0053207 -2.6549e-05 0.1021" rpy="0 0 0"/>
      <mass value="1.5795"/>
      <inertia ixx="0.011833" iyy="0.0082709" izz="0.0049661"
               ixy="-4.4669e-06" ixz="4.9425e-05" iyz="4.2124e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.08"/></geometry>
      <material name="base_grey"><color rgba="0.18 0.18 0.20 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.005 0 0.105" rpy="0 0 0"/>
      <geometry><box size="0.04 0.26 0.17"/></geometry>
      <material name="arm_red"><color rgba="0.72 0.09 0.09 1"/></material>
    </visual>
  </link>

  <joint name="head_pan" type="revolute">
    <parent link="right_l0"/>
    <child link="head"/>
    <origin xyz="0 0 0.2965" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-5.0952" upper="0.9064" velocity="1.8" effort="8"/>
  </joint>

  <!-- Navigator buttons on the shoulder (a frame; tiny published inertia). -->
  <link name="right_torso_itb">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" iyy="1e-08" izz="1e-08" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.005" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.01"/></geometry>
      <material name="button_black"><color rgba="0.05 0.05 0.05 1"/></material>
    </visual>
  </link>

  <joint name="right_torso_itb" type="fixed">
    <parent link="right_l0"/>
    <child link="right_torso_itb"/>
    <origin xyz="-0.055 0 0.22" rpy="0 -1.57079632679 0"/>
  </joint>

  <!-- Link 1: z is the j1 axis; j2 sits 0.1425 m along it, 0.14 m out along -y. -->
  <link name="right_l1">
    <inertial>
      <origin xyz="-0.0030849 -0.026811 0.092521" rpy="0 0 0"/>
      <mass value="4.505"/>
      <inertia ixx="0.022398" iyy="0.014613" izz="0.017295"
               ixy="-0.00023985" ixz="-0.00029361" iyz="-0.00608749"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.12"/></geometry>
      <material name="base_grey"><color rgba="0.18 0.18 0.20 1"/></material>
    </visual>
    <visual>
      <origin xyz="0 0 0.105" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.09"/></geometry>
      <material name="arm_red"><color rgba="0.72 0.09 0.09 1"/></material>
    </visual>
    <visual>
      <origin xyz="0 -0.06 0.1425" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.065" length="0.12"/></geometry>
      <material name="arm_red"><color rgba="0.72 0.09 0.09 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 -0.03 0.1" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
  </link>

  <joint name="right_j1" type="revolute">
    <parent link="right_l0"/>
    <child link="right_l1"/>
    <origin xyz="0.081 0.05 0.237" rpy="-1.57079632679 1.57079632679 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.8095" upper="2.2736" velocity="1.328" effort="80.0"/>
  </joint>

  <!-- Link 2, the upper arm: 0.26 m along its own z (the j2 axis). -->
  <link name="right_l2">
    <inertial>
      <origin xyz="-0.00016044 -0.014967 0.13582" rpy="0 0 0"/>
      <mass value="1.745"/>
      <inertia ixx="0.025506" iyy="0.0253" izz="0.0034179"
               ixy="4.4201e-06" ixz="1.4965e-05" iyz="-0.00332039"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.25"/></geometry>
      <material name="arm_red"><color rgba="0.72 0.09 0.09 1"/></material>
    </visual>
    <visual>
      <origin xyz="0 -0.03 0.26" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
      <material name="base_grey"><color rgba="0.18 0.18 0.20 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.32"/></geometry>
    </collision>
  </link>

  <joint name="right_j2" type="revolute">
    <parent link="right_l1"/>
    <child link="right_l2"/>
    <origin xyz="0 -0.14 0.1425" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0426" upper="3.0426" velocity="1.957" effort="40.0"/>
  </joint>

  <!-- Link 3, the elbow: j4 sits 0.1265 m down its z, 0.125 m out along -y. -->
  <link name="right_l3">
    <inertial>
      <origin xyz="-0.0048135 -0.0281 -0.084154" rpy="0 0 0"/>
      <mass value="2.5097"/>
      <inertia ixx="0.01016" iyy="0.0065685" izz="0.0069078"
               ixy="-9.7452e-06" ixz="0.00026624" iyz="0.0030316"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.065" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
      <material name="arm_red"><color rgba="0.72 0.09 0.09 1"/></material>
    </visual>
    <visual>
      <origin xyz="0 -0.06 -0.1265" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.055" length="0.12"/></geometry>
      <material name="base_grey"><color rgba="0.18 0.18 0.20 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 -0.03 -0.1" rpy="0 0 0"/>
      <geometry><sphere radius="0.08"/></geometry>
    </collision>
  </link>

  <joint name="right_j3" type="revolute">
    <parent link="right_l2"/>
    <child link="right_l3"/>
    <origin xyz="0 -0.042 0.26" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0439" upper="3.0439" velocity="1.957" effort="40.0"/>
  </joint>

  <!-- Link 4, the forearm: 0.275 m along its own z (the j4 axis). -->
  <link name="right_l4">
    <inertial>
      <origin xyz="-0.0018844 0.0069001 0.1341" rpy="0 0 0"/>
      <mass value="1.1136"/>
      <inertia ixx="0.013557" iyy="0.013555" izz="0.0013658"
               ixy="1.8119e-05" ixz="0.00013524" iyz="0.00105611"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1375" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.275"/></geometry>
      <material name="arm_red"><color rgba="0.72 0.09 0.09 1"/></material>
    </visual>
    <visual>
      <origin xyz="0 0.02 0.275" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.10"/></geometry>
      <material name="base_grey"><color rgba="0.18 0.18 0.20 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.30"/></geometry>
    </collision>
  </link>

  <joint name="right_j4" type="revolute">
    <parent link="right_l3"/>
    <child link="right_l4"/>
    <origin xyz="0 -0.125 -0.1265" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9761" upper="2.9761" velocity="3.485" effort="9.0"/>
  </joint>

  <!-- Navigator buttons on the forearm (a frame; tiny published inertia). -->
  <link name="right_arm_itb">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" iyy="1e-08" izz="1e-08" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.005" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.01"/></geometry>
      <material name="button_black"><color rgba="0.05 0.05 0.05 1"/></material>
    </visual>
  </link>

  <joint name="right_arm_itb" type="fixed">
    <parent link="right_l4"/>
    <child link="right_arm_itb"/>
    <origin xyz="-0.055 0 0.075" rpy="0 -1.57079632679 0"/>
  </joint>

  <!-- Link 5, the wrist: j6 sits 0.1053 m along its z, 0.11 m out along -y. -->
  <link name="right_l5">
    <inertial>
      <origin xyz="0.0061133 -0.023697 0.076416" rpy="0 0 0"/>
      <mass value="1.5625"/>
      <inertia ixx="0.0047328" iyy="0.0029676" izz="0.0031762"
               ixy="0.00011526" ixz="4.6269e-05" iyz="-0.0011557"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.10"/></geometry>
      <material name="arm_red"><color rgba="0.72 0.09 0.09 1"/></material>
    </visual>
    <visual>
      <origin xyz="0 -0.045 0.1053" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="arm_red"><color rgba="0.72 0.09 0.09 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 -0.03 0.09" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
  </link>

  <joint name="right_j5" type="revolute">
    <parent link="right_l4"/>
    <child link="right_l5"/>
    <origin xyz="0 0.031 0.275" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9761" upper="2.9761" velocity="3.485" effort="9.0"/>
  </joint>

  <!-- Wrist camera, looking along its z. -->
  <link name="right_hand_camera">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.02"/></geometry>
      <material name="button_black"><color rgba="0.05 0.05 0.05 1"/></material>
    </visual>
  </link>

  <joint name="right_hand_camera" type="fixed">
    <parent link="right_l5"/>
    <child link="right_hand_camera"/>
    <origin xyz="0.039552 -0.033 0.0695" rpy="0 1.57079632679 0"/>
  </joint>

  <link name="right_wrist"/>

  <joint name="right_wrist" type="fixed">
    <parent link="right_l5"/>
    <child link="right_wrist"/>
    <origin xyz="0 0 0.10541" rpy="1.57079632679 0 0"/>
  </joint>

  <!-- Link 6, the flange: turns about its z (the j6 axis). -->
  <link name="right_l6">
    <inertial>
      <origin xyz="-8.0726e-06 0.0085838 -0.0049566" rpy="0 0 0"/>
      <mass value="0.3292"/>
      <!-- The published tensor plus right_hand's products of inertia, rotated by that
           joint's 90° about z (see the note at the top); digits as computed. -->
      <inertia ixx="0.0003110499999934641" iyy="0.0002154900000065359" izz="0.00035976"
               ixy="1.4671000000000022e-06" ixz="-3.807399967320505e-07" iyz="-8.443299996732051e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.045"/></geometry>
      <material name="base_grey"><color rgba="0.18 0.18 0.20 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.05"/></geometry>
    </collision>
  </link>

  <joint name="right_j6" type="revolute">
    <parent link="right_l5"/>
    <child link="right_l6"/>
    <origin xyz="0 -0.11 0.1053" rpy="-1.57079632679 -0.17453 3.1416"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.7124" upper="4.7124" velocity="4.545" effort="9.0"/>
  </joint>

  <!-- Tool flange frame: the hand (the scenario's contact sphere is centred here). -->
  <link name="right_hand">
    <inertial>
      <origin xyz="1e-08 1e-08 1e-08" rpy="0 0 0"/>
      <mass value="1e-08"/>
      <inertia ixx="1e-08" iyy="1e-08" izz="1e-08" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.005" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.01"/></geometry>
      <material name="button_black"><color rgba="0.05 0.05 0.05 1"/></material>
    </visual>
  </link>

  <joint name="right_hand" type="fixed">
    <parent link="right_l6"/>
    <child link="right_hand"/>
    <origin xyz="0 0 0.0245" rpy="0 0 1.570796"/>
  </joint>

  <!-- ====== Helper links (mass 1e-8 kg; see the note at the top) ========== -->

  <link name="right_l1_2">
    <inertial>
      <origin xyz="1e-08 1e-08 1e-08" rpy="0 0 0"/>
      <mass value="1e-08"/>
      <inertia ixx="1e-08" iyy="1e-08" izz="1e-08" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>

  <joint name="right_j1_2" type="fixed">
    <parent link="right_l1"/>
    <child link="right_l1_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="right_l2_2">
    <inertial>
      <origin xyz="1e-08 1e-08 1e-08" rpy="0 0 0"/>
      <mass value="1e-08"/>
      <inertia ixx="1e-08" iyy="1e-08" izz="1e-08" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>

  <joint name="right_j2_2" type="fixed">
    <parent link="right_l2"/>
    <child link="right_l2_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="right_l4_2">
    <inertial>
      <origin xyz="1e-08 1e-08 1e-08" rpy="0 0 0"/>
      <mass value="1e-08"/>
      <inertia ixx="1e-08" iyy="1e-08" izz="1e-08" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>

  <joint name="right_j4_2" type="fixed">
    <parent link="right_l4"/>
    <child link="right_l4_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- ======================= Head subtree (continued) ===================== -->

  <link name="screen">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" iyy="1e-08" izz="1e-08" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.001" rpy="0 0 0"/>
      <geometry><box size="0.22 0.13 0.004"/></geometry>
      <material name="button_black"><color rgba="0.05 0.05 0.05 1"/></material>
    </visual>
  </link>

  <joint name="display_joint" type="fixed">
    <parent link="head"/>
    <child link="screen"/>
    <origin xyz="0.03 0 0.105" rpy="1.57079632679 0 1.57079632679"/>
  </joint>

  <link name="head_camera"/>

  <joint name="head_camera" type="fixed">
    <parent link="head"/>
    <child link="head_camera"/>
    <origin xyz="0.0228027 0 0.216572" rpy="-2.1293 0 -1.57079632679"/>
  </joint>

</robot>
