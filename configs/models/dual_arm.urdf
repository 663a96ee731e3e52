<?xml version="1.0"?>
<!-- Generated from dual_arm.toml by `edm model export`. -->
<robot name="dual_arm">
  <link name="spacecraft">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="800.0"/>
      <inertia ixx="341.333333" ixy="0.0" ixz="0.0" iyy="437.333333" iyz="0.0" izz="437.333333"/>
    </inertial>
  </link>
  <link name="left_link1">
    <inertial>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 0.0 0.0"/>
      <mass value="6.0"/>
      <inertia ixx="0.04875" ixy="0.0" ixz="0.0" iyy="0.04875" iyz="0.0" izz="0.0075"/>
    </inertial>
  </link>
  <link name="left_link2">
    <inertial>
      <origin xyz="0.0 0.0 0.4" rpy="0.0 0.0 0.0"/>
      <mass value="8.0"/>
      <inertia ixx="0.431667" ixy="0.0" ixz="0.0" iyy="0.431667" iyz="0.0" izz="0.01"/>
    </inertial>
  </link>
  <link name="left_link3">
    <inertial>
      <origin xyz="0.0 0.0 0.35" rpy="0.0 0.0 0.0"/>
      <mass value="5.0"/>
      <inertia ixx="0.207292" ixy="0.0" ixz="0.0" iyy="0.207292" iyz="0.0" izz="0.00625"/>
    </inertial>
  </link>
  <link name="left_link4">
    <inertial>
      <origin xyz="0.0 0.0 0.05" rpy="0.0 0.0 0.0"/>
      <mass value="2.0"/>
      <inertia ixx="0.002917" ixy="0.0" ixz="0.0" iyy="0.002917" iyz="0.0" izz="0.0025"/>
    </inertial>
  </link>
  <link name="left_link5">
    <inertial>
      <origin xyz="0.0 0.0 0.05" rpy="0.0 0.0 0.0"/>
      <mass value="1.5"/>
      <inertia ixx="0.002188" ixy="0.0" ixz="0.0" iyy="0.002188" iyz="0.0" izz="0.001875"/>
    </inertial>
  </link>
  <link name="left_link6">
    <inertial>
      <origin xyz="0.0 0.0 0.05" rpy="0.0 0.0 0.0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001458" ixy="0.0" ixz="0.0" iyy="0.001458" iyz="0.0" izz="0.00125"/>
    </inertial>
  </link>
  <link name="left_gripper">
    <inertial>
      <origin xyz="0.0 0.0 0.05" rpy="0.0 0.0 0.0"/>
      <mass value="0.8"/>
      <inertia ixx="0.002" ixy="0.0" ixz="0.0" iyy="0.002" iyz="0.0" izz="0.001"/>
    </inertial>
  </link>
  <link name="left_tool">
  </link>
  <link name="right_link1">
    <inertial>
      <origin xyz="0.0 0.0 0.125" rpy="0.0 0.0 0.0"/>
      <mass value="5.0"/>
      <inertia ixx="0.029167" ixy="0.0" ixz="0.0" iyy="0.029167" iyz="0.0" izz="0.00625"/>
    </inertial>
  </link>
  <link name="right_link2">
    <inertial>
      <origin xyz="0.0 0.0 0.3" rpy="0.0 0.0 0.0"/>
      <mass value="7.0"/>
      <inertia ixx="0.214375" ixy="0.0" ixz="0.0" iyy="0.214375" iyz="0.0" izz="0.00875"/>
    </inertial>
  </link>
  <link name="right_link3">
    <inertial>
      <origin xyz="0.0 0.0 0.25" rpy="0.0 0.0 0.0"/>
      <mass value="4.0"/>
      <inertia ixx="0.085833" ixy="0.0" ixz="0.0" iyy="0.085833" iyz="0.0" izz="0.005"/>
    </inertial>
  </link>
  <link name="right_link4">
    <inertial>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 0.0 0.0"/>
      <mass value="2.0"/>
      <inertia ixx="0.01625" ixy="0.0" ixz="0.0" iyy="0.01625" iyz="0.0" izz="0.0025"/>
    </inertial>
  </link>
  <link name="right_link5">
    <inertial>
      <origin xyz="0.0 0.0 0.04" rpy="0.0 0.0 0.0"/>
      <mass value="1.5"/>
      <inertia ixx="0.001738" ixy="0.0" ixz="0.0" iyy="0.001738" iyz="0.0" izz="0.001875"/>
    </inertial>
  </link>
  <link name="right_link6">
    <inertial>
      <origin xyz="0.0 0.0 0.04" rpy="0.0 0.0 0.0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001158" ixy="0.0" ixz="0.0" iyy="0.001158" iyz="0.0" izz="0.00125"/>
    </inertial>
  </link>
  <link name="right_gripper">
    <inertial>
      <origin xyz="0.0 0.0 0.05" rpy="0.0 0.0 0.0"/>
      <mass value="0.8"/>
      <inertia ixx="0.002" ixy="0.0" ixz="0.0" iyy="0.002" iyz="0.0" izz="0.001"/>
    </inertial>
  </link>
  <link name="right_tool">
  </link>
  <joint name="left_joint1" type="revolute">
    <parent link="spacecraft"/>
    <child link="left_link1"/>
    <origin xyz="1.0 0.5 0.0" rpy="0.0 1.5707963267948966 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.0" upper="3.0" velocity="1.5" effort="150.0"/>
  </joint>
  <joint name="left_joint2" type="revolute">
    <parent link="left_link1"/>
    <child link="left_link2"/>
    <origin xyz="0.0 0.0 0.3" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-3.0" upper="3.0" velocity="1.5" effort="150.0"/>
  </joint>
  <joint name="left_joint3" type="revolute">
    <parent link="left_link2"/>
    <child link="left_link3"/>
    <origin xyz="0.0 0.0 0.8" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-3.0" upper="3.0" velocity="1.5" effort="150.0"/>
  </joint>
  <joint name="left_joint4" type="revolute">
    <parent link="left_link3"/>
    <child link="left_link4"/>
    <origin xyz="0.0 0.0 0.7" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.0" upper="3.0" velocity="1.5" effort="150.0"/>
  </joint>
  <joint name="left_joint5" type="revolute">
    <parent link="left_link4"/>
    <child link="left_link5"/>
    <origin xyz="0.0 0.0 0.1" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-3.0" upper="3.0" velocity="1.5" effort="150.0"/>
  </joint>
  <joint name="left_joint6" type="revolute">
    <parent link="left_link5"/>
    <child link="left_link6"/>
    <origin xyz="0.0 0.0 0.1" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.0" upper="3.0" velocity="1.5" effort="150.0"/>
  </joint>
  <joint name="left_gripper_mount" type="fixed">
    <parent link="left_link6"/>
    <child link="left_gripper"/>
    <origin xyz="0.0 0.0 0.1" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="left_tool_mount" type="fixed">
    <parent link="left_gripper"/>
    <child link="left_tool"/>
    <origin xyz="0.0 0.0 0.1" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="right_joint1" type="revolute">
    <parent link="spacecraft"/>
    <child link="right_link1"/>
    <origin xyz="1.0 -0.5 0.0" rpy="0.0 1.5707963267948966 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.0" upper="3.0" velocity="1.5" effort="150.0"/>
  </joint>
  <joint name="right_joint2" type="revolute">
    <parent link="right_link1"/>
    <child link="right_link2"/>
    <origin xyz="0.0 0.0 0.25" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-3.0" upper="3.0" velocity="1.5" effort="150.0"/>
  </joint>
  <joint name="right_joint3" type="revolute">
    <parent link="right_link2"/>
    <child link="right_link3"/>
    <origin xyz="0.0 0.0 0.6" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-3.0" upper="3.0" velocity="1.5" effort="150.0"/>
  </joint>
  <joint name="right_joint4" type="prismatic">
    <parent link="right_link3"/>
    <child link="right_link4"/>
    <origin xyz="0.0 0.0 0.5" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="0.0" upper="0.4" velocity="0.2" effort="300.0"/>
  </joint>
  <joint name="right_joint5" type="revolute">
    <parent link="right_link4"/>
    <child link="right_link5"/>
    <origin xyz="0.0 0.0 0.3" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.0" upper="3.0" velocity="1.5" effort="150.0"/>
  </joint>
  <joint name="right_joint6" type="revolute">
    <parent link="right_link5"/>
    <child link="right_link6"/>
    <origin xyz="0.0 0.0 0.08" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-3.0" upper="3.0" velocity="1.5" effort="150.0"/>
  </joint>
  <joint name="right_gripper_mount" type="fixed">
    <parent link="right_link6"/>
    <child link="right_gripper"/>
    <origin xyz="0.0 0.0 0.08" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="right_tool_mount" type="fixed">
    <parent link="right_gripper"/>
    <child link="right_tool"/>
    <origin xyz="0.0 0.0 0.1" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
