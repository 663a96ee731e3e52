<?xml version="1.0"?>
<!-- Generated from arm7_large_spacecraft.toml by `edm model export`. -->
<robot name="arm7_large_spacecraft">
  <link name="spacecraft">
    <inertial>
      <origin xyz="0.02 0.01 -0.05" rpy="0.0 0.0 0.0"/>
      <mass value="2000.0"/>
      <inertia ixx="1206.666667" ixy="15.0" ixz="0.0" iyy="1581.666667" iyz="0.0" izz="1708.333333"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.0 -0.03 0.12" rpy="0.0 0.0 0.0"/>
      <mass value="4.0"/>
      <inertia ixx="0.1" ixy="0.001" ixz="0.0" iyy="0.09" iyz="0.0" izz="0.02"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.0 0.035 0.07" rpy="0.0 0.0 0.0"/>
      <mass value="4.0"/>
      <inertia ixx="0.05" ixy="0.0" ixz="0.0" iyy="0.018" iyz="0.002" izz="0.044"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.0 0.03 0.13" rpy="0.0 0.0 0.0"/>
      <mass value="3.0"/>
      <inertia ixx="0.08" ixy="0.0" ixz="0.0" iyy="0.075" iyz="0.0" izz="0.01"/>
    </inertial>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0.0 0.067 0.034" rpy="0.0 0.0 0.0"/>
      <mass value="2.7"/>
      <inertia ixx="0.03" ixy="0.0" ixz="0.0005" iyy="0.01" iyz="0.0" izz="0.029"/>
    </inertial>
  </link>
  <link name="link5">
    <inertial>
      <origin xyz="0.0 0.021 0.076" rpy="0.0 0.0 0.0"/>
      <mass value="1.7"/>
      <inertia ixx="0.02" ixy="0.0" ixz="0.0" iyy="0.018" iyz="0.0" izz="0.005"/>
    </inertial>
  </link>
  <link name="link6">
    <inertial>
      <origin xyz="0.0 0.0006 0.0004" rpy="0.0 0.0 0.0"/>
      <mass value="1.8"/>
      <inertia ixx="0.005" ixy="0.0" ixz="0.0" iyy="0.0036" iyz="0.0" izz="0.0047"/>
    </inertial>
  </link>
  <link name="link7">
    <inertial>
      <origin xyz="0.0 0.0 0.02" rpy="0.0 0.0 0.0"/>
      <mass value="0.3"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.001" iyz="0.0" izz="0.001"/>
    </inertial>
  </link>
  <link name="flange">
    <inertial>
      <origin xyz="0.0 0.0 0.03" rpy="0.0 0.0 0.0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0008" ixy="0.0" ixz="0.0" iyy="0.0008" iyz="0.0" izz="0.0012"/>
    </inertial>
  </link>
  <link name="tool">
  </link>
  <joint name="joint1" type="revolute">
    <parent link="spacecraft"/>
    <child link="link1"/>
    <origin xyz="1.25 0.0 0.3" rpy="0.0 1.5707963267948966 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-2.96" upper="2.96" velocity="1.48" effort="320.0"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.0 0.0 0.36" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.09" upper="2.09" velocity="1.48" effort="320.0"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.0 0.01 0.21" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-2.96" upper="2.96" velocity="1.75" effort="176.0"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.0 0.0 0.21" rpy="0.0 0.0 0.049999999999999996"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.09" upper="2.09" velocity="1.31" effort="176.0"/>
  </joint>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0.0 -0.01 0.2" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-2.96" upper="2.96" velocity="2.27" effort="110.0"/>
  </joint>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0.0 0.0 0.2" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.09" upper="2.09" velocity="2.36" effort="40.0"/>
  </joint>
  <joint name="joint7" type="continuous">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0.0 0.0 0.081" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit velocity="2.36" effort="40.0"/>
  </joint>
  <joint name="flange_mount" type="fixed">
    <parent link="link7"/>
    <child link="flange"/>
    <origin xyz="0.0 0.0 0.045" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="flange"/>
    <child link="tool"/>
    <origin xyz="0.0 0.0 0.1" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
