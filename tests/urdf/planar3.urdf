<?xml version="1.0"?>
<!-- Planar 3-link arm in the vertical x-z plane (z up, gravity -z).
     Revolute joints about y; links lie along x with lengths 1.0, 0.8, 0.3,
     masses 1.0, 1.0, 0.5, COM at mid-link, rod inertia (ixx = 1e-3 m,
     iyy = izz = m l^2 / 12). Massless `tool` frame at the end of `hand`.
     Note: with axis +y a positive angle turns the arm from +x towards -z. -->
<robot name="planar3">
  <link name="base"/>

  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>

  <link name="upper_arm">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <!-- l = 1.0: m l^2 / 12 = 1/12 -->
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08333333333333333" iyz="0" izz="0.08333333333333333"/>
    </inertial>
  </link>

  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>

  <link name="forearm">
    <inertial>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <!-- l = 0.8: m l^2 / 12 = 0.64/12 -->
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.05333333333333334" iyz="0" izz="0.05333333333333334"/>
    </inertial>
  </link>

  <joint name="wrist" type="revolute">
    <parent link="forearm"/>
    <child link="hand"/>
    <origin xyz="0.8 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="50" velocity="10"/>
  </joint>

  <link name="hand">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <!-- l = 0.3: m l^2 / 12 = 0.5*0.09/12 -->
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.00375" iyz="0" izz="0.00375"/>
    </inertial>
  </link>

  <joint name="tool_mount" type="fixed">
    <parent link="hand"/>
    <child link="tool"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>

  <link name="tool"/>
</robot>
