<?xml version="1.0"?>
<!-- Spatial 3-joint tree with offsets, for testing general kinematics/dynamics:
     - turret: continuous about z (Pinocchio nq = 2, nv = 1)
     - pitch:  revolute about y
     - slide:  prismatic along the tilted unit axis (0, 0.6, 0.8)
     Every joint origin has nonzero xyz and rpy; every inertial has nonzero
     xyz and rpy and a full (rotated box/cylinder) inertia tensor.
     Branch: `camera` (with mass) on a fixed joint off `column`;
     massless `tool` frame on a fixed joint at the end of `carriage`. -->
<robot name="spatial3">
  <link name="base"/>

  <joint name="turret" type="continuous">
    <parent link="base"/>
    <child link="column"/>
    <origin xyz="0.05 -0.03 0.25" rpy="0.1 -0.05 0.3"/>
    <axis xyz="0 0 1"/>
    <limit effort="80" velocity="5"/>
  </joint>

  <link name="column">
    <inertial>
      <origin xyz="0.01 0.02 0.2" rpy="0.2 0.1 -0.3"/>
      <mass value="2.0"/>
      <inertia ixx="0.028341" ixy="-0.00042" ixz="0.001164" iyy="0.028264" iyz="0.004207" izz="0.004861"/>
    </inertial>
  </link>

  <joint name="camera_mount" type="fixed">
    <parent link="column"/>
    <child link="camera"/>
    <origin xyz="0.08 0.05 0.3" rpy="0 0.4 -0.6"/>
  </joint>

  <link name="camera">
    <inertial>
      <origin xyz="0.02 0 0.01" rpy="0.1 0 0.2"/>
      <mass value="0.3"/>
      <inertia ixx="0.000289" ixy="-5.8e-05" ixz="5e-06" iyy="0.000177" iyz="-2e-06" izz="0.000339"/>
    </inertial>
  </link>

  <joint name="pitch" type="revolute">
    <parent link="column"/>
    <child link="boom"/>
    <origin xyz="0.02 0.06 0.42" rpy="0.25 -0.15 0.1"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="60" velocity="5"/>
  </joint>

  <link name="boom">
    <inertial>
      <origin xyz="0.3 0.01 -0.02" rpy="0.05 0.1 0.2"/>
      <mass value="1.5"/>
      <inertia ixx="0.002624" ixy="0.006495" ixz="0.004361" iyy="0.044618" iyz="-0.000659" izz="0.045157"/>
    </inertial>
  </link>

  <joint name="slide" type="prismatic">
    <parent link="boom"/>
    <child link="carriage"/>
    <origin xyz="0.55 0.02 0.03" rpy="-0.2 0.3 0.15"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-0.2" upper="0.3" effort="200" velocity="1"/>
  </joint>

  <link name="carriage">
    <inertial>
      <origin xyz="0.01 0.03 0.05" rpy="-0.15 0.2 0.1"/>
      <mass value="0.7"/>
      <inertia ixx="0.002431" ixy="-6.5e-05" ixz="-0.000454" iyy="0.00268" iyz="-0.000227" izz="0.000723"/>
    </inertial>
  </link>

  <joint name="tool_mount" type="fixed">
    <parent link="carriage"/>
    <child link="tool"/>
    <origin xyz="0.04 0.05 0.12" rpy="0.3 -0.2 0.5"/>
  </joint>

  <link name="tool"/>
</robot>
