<?xml version="1.0"?>
<robot name="sphere_wheels">
  <!-- wheels whose collision is a sphere of radius 0.1 m -->
  <link name="base_link"><inertial><mass value="20"/><inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.5"/></inertial><visual><origin xyz="0 0 0.2"/><geometry><box size="0.6 0.4 0.2"/></geometry></visual></link>
  <link name="wheel_left_link"><inertial><mass value="1.0"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
  <joint name="wheel_left_joint" type="continuous"><parent link="base_link"/><child link="wheel_left_link"/><origin xyz="0 0.25 0.1"/><axis xyz="0 1 0"/><limit effort="10" velocity="20"/></joint>
  <link name="wheel_right_link"><inertial><mass value="1.0"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
  <joint name="wheel_right_joint" type="continuous"><parent link="base_link"/><child link="wheel_right_link"/><origin xyz="0 -0.25 0.1"/><axis xyz="0 1 0"/><limit effort="10" velocity="20"/></joint>
  <link name="lift_link"><inertial><mass value="3.0"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <joint name="lift_joint" type="prismatic"><parent link="base_link"/><child link="lift_link"/><origin xyz="0.2 0 0.3"/><axis xyz="0 0 1"/><limit lower="0" upper="0.3" effort="300" velocity="0.1"/></joint>
  <link name="upper_arm_link"><inertial><origin xyz="0.2 0 0"/><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial></link>
  <joint name="shoulder_joint" type="revolute"><parent link="lift_link"/><child link="upper_arm_link"/><origin xyz="0.0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="40" velocity="2"/></joint>
  <link name="forearm_link"><inertial><origin xyz="0.2 0 0"/><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial></link>
  <joint name="elbow_joint" type="revolute"><parent link="upper_arm_link"/><child link="forearm_link"/><origin xyz="0.4 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="40" velocity="2"/></joint>
  <link name="tool_link"/>
  <joint name="tool_joint" type="fixed"><parent link="forearm_link"/><child link="tool_link"/><origin xyz="0.35 0 0"/></joint>
</robot>
