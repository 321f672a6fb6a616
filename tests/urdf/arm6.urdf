<?xml version="1.0"?>
<!-- 6R industrial-style arm (KUKA-like layout with a compact spherical wrist),
     z up, gravity -z. At q = 0 the upper arm points up (+z) and the forearm
     and wrist point along +x.
       base height 0.40 m (shoulder_pan at z = 0.2, shoulder_lift at z = 0.4)
       upper arm   0.45 m (shoulder_lift -> elbow, along z)
       forearm     0.40 m (elbow -> wrist centre, along x; wrist_roll at 0.3)
       wrist       wrist centre -> flange_roll 0.08 m, flange -> tool 0.02 m
     Joint axes: z, y, y, x, y, x. Masses 3.7, 4.0, 2.3, 1.0, 0.7, 0.5 kg
     (the fixed base's 4.0 kg does not enter the dynamics). Inertias are
     slightly rotated cylinders/boxes (full tensors).
     `tool` is a massless frame at the flange; its z axis points out of the
     flange (along the flange link's +x). -->
<robot name="arm6">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.019733" ixy="0" ixz="0" iyy="0.019733" iyz="0" izz="0.0128"/>
    </inertial>
  </link>

  <joint name="shoulder_pan" type="revolute">
    <parent link="base"/>
    <child link="turntable"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="150" velocity="3.0"/>
  </joint>

  <link name="turntable">
    <inertial>
      <origin xyz="0.0 0.005 0.09" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.020127" ixy="0.000329" ixz="0.0004" iyy="0.018392" iyz="0.00053" izz="0.014021"/>
    </inertial>
  </link>

  <joint name="shoulder_lift" type="revolute">
    <parent link="turntable"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="150" velocity="3.0"/>
  </joint>

  <link name="upper_arm">
    <inertial>
      <origin xyz="0.005 0.0 0.2" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.069736" ixy="0.000139" ixz="-0.004135" iyy="0.069927" iyz="0.002171" izz="0.005337"/>
    </inertial>
  </link>

  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.45" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="100" velocity="3.0"/>
  </joint>

  <link name="forearm">
    <inertial>
      <origin xyz="0.15 0.0 0.01" rpy="0 0 0"/>
      <mass value="2.3"/>
      <inertia ixx="0.001962" ixy="-0.001186" ixz="-0.001484" iyy="0.031539" iyz="-5.9e-05" izz="0.031512"/>
    </inertial>
  </link>

  <joint name="wrist_roll" type="revolute">
    <parent link="forearm"/>
    <child link="wrist_a"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.05" upper="3.05" effort="30" velocity="4.0"/>
  </joint>

  <link name="wrist_a">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.000621" ixy="5.2e-05" ixz="4.2e-05" iyy="0.001134" iyz="-4e-06" izz="0.001136"/>
    </inertial>
  </link>

  <joint name="wrist_pitch" type="revolute">
    <parent link="wrist_a"/>
    <child link="wrist_b"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.1" upper="2.1" effort="30" velocity="4.0"/>
  </joint>

  <link name="wrist_b">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.000581" ixy="1.5e-05" ixz="2e-06" iyy="0.000505" iyz="3.2e-05" izz="0.000652"/>
    </inertial>
  </link>

  <joint name="flange_roll" type="revolute">
    <parent link="wrist_b"/>
    <child link="flange"/>
    <origin xyz="0.08 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.05" upper="3.05" effort="20" velocity="5.0"/>
  </joint>

  <link name="flange">
    <inertial>
      <origin xyz="0.01 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000305" ixy="6e-06" ixz="-1e-05" iyy="0.00022" iyz="-1e-06" izz="0.000221"/>
    </inertial>
  </link>

  <joint name="tool_mount" type="fixed">
    <parent link="flange"/>
    <child link="tool"/>
    <origin xyz="0.02 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>

  <link name="tool"/>
</robot>
