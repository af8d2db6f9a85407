"""A three-joint arm on a cart whose wheels have no limits (effort="0" velocity="0") and no casters: its URDF
and a scenario moving the arm alone (the retiming tests)."""

ARM_URDF = """<?xml version="1.0"?>
<robot name="arm_on_cart">
  <link name="base_link">
    <inertial><origin xyz="-0.3 0 0.2"/><mass value="30"/>
      <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="wheel_left_link">
    <collision><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.15" length="0.05"/></geometry></collision>
  </link>
  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/><child link="wheel_left_link"/><origin xyz="-0.3 0.25 0.15"/><axis xyz="0 1 0"/>
    <limit effort="0" velocity="0"/>
  </joint>
  <link name="wheel_right_link">
    <collision><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.15" length="0.05"/></geometry></collision>
  </link>
  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/><child link="wheel_right_link"/><origin xyz="-0.3 -0.25 0.15"/><axis xyz="0 1 0"/>
    <limit effort="0" velocity="0"/>
  </joint>
  <link name="link_1">
    <inertial><origin xyz="0 0 0.1"/><mass value="2"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="4" velocity="1.5"/>
  </joint>
  <link name="link_2">
    <inertial><origin xyz="0.2 0 0"/><mass value="2"/>
      <inertia ixx="0.005" iyy="0.03" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="25" velocity="1.5"/>
  </joint>
  <link name="link_3">
    <inertial><origin xyz="0.15 0 0"/><mass value="1"/>
      <inertia ixx="0.002" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/><origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="6" velocity="2"/>
  </joint>
</robot>
"""

ARM_SCENARIO = """robot = "arm.urdf"
[time]
duration = 2.0
dt = 0.01
[joints.joint_1]
type = "poly5"
goal = [1.0]
[joints.joint_2]
type = "poly5"
start = [0.3]
goal = [-0.8]
[joints.joint_3]
type = "poly5"
start = [-0.5]
goal = [1.0]
"""
