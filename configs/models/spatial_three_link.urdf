<?xml version="1.0"?>
<!-- Generated from spatial_three_link.toml by `edm model export`. -->
<robot name="spatial_three_link">
  <link name="spacecraft">
    <inertial>
      <origin xyz="0.05 -0.02 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="200.0"/>
      <inertia ixx="40.666667" ixy="0.0" ixz="0.0" iyy="54.166667" iyz="0.0" izz="61.5"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 0.0 0.0"/>
      <mass value="5.0"/>
      <inertia ixx="0.0455" ixy="0.0" ixz="0.0" iyy="0.0455" iyz="0.0" izz="0.016"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.5 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="8.0"/>
      <inertia ixx="0.0144" ixy="0.0" ixz="0.0" iyy="0.673867" iyz="0.0" izz="0.673867"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.5 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="6.0"/>
      <inertia ixx="0.0075" ixy="0.0" ixz="0.0" iyy="0.50375" iyz="0.0" izz="0.50375"/>
    </inertial>
  </link>
  <link name="gripper">
    <inertial>
      <origin xyz="0.04 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="1.5"/>
      <inertia ixx="0.004" ixy="0.0" ixz="0.0" iyy="0.003" iyz="0.0" izz="0.0035"/>
    </inertial>
  </link>
  <link name="tool">
  </link>
  <joint name="shoulder_yaw" type="revolute">
    <parent link="spacecraft"/>
    <child link="link1"/>
    <origin xyz="0.3 0.2 0.5" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.14159" upper="3.14159" velocity="2.0" effort="200.0"/>
  </joint>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.0 0.0 0.3" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.0" upper="2.0" velocity="2.0" effort="200.0"/>
  </joint>
  <joint name="elbow_pitch" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="1.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.6" upper="2.6" velocity="2.0" effort="150.0"/>
  </joint>
  <joint name="gripper_mount" type="fixed">
    <parent link="link3"/>
    <child link="gripper"/>
    <origin xyz="1.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="gripper"/>
    <child link="tool"/>
    <origin xyz="0.12 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
