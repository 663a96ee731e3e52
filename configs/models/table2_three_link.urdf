<?xml version="1.0"?>
<!-- Generated from table2_three_link.toml by `edm model export`. -->
<robot name="table2_three_link">
  <link name="spacecraft">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="10.0"/>
      <inertia ixx="1.6666666666666667" ixy="0.0" ixz="0.0" iyy="1.6666666666666667" iyz="0.0" izz="1.6666666666666667"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.5 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0001" ixy="0.0" ixz="0.0" iyy="0.08333333333333333" iyz="0.0" izz="0.08333333333333333"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.5 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0001" ixy="0.0" ixz="0.0" iyy="0.08333333333333333" iyz="0.0" izz="0.08333333333333333"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.5 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0001" ixy="0.0" ixz="0.0" iyy="0.08333333333333333" iyz="0.0" izz="0.08333333333333333"/>
    </inertial>
  </link>
  <link name="tip">
  </link>
  <joint name="joint1" type="revolute">
    <parent link="spacecraft"/>
    <child link="link1"/>
    <origin xyz="0.5 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.14159" upper="3.14159" velocity="5.0" effort="50.0"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.14159" upper="3.14159" velocity="5.0" effort="50.0"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="1.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.14159" upper="3.14159" velocity="5.0" effort="50.0"/>
  </joint>
  <joint name="tip_mount" type="fixed">
    <parent link="link3"/>
    <child link="tip"/>
    <origin xyz="1.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
