<?xml version="1.0"?>
<!-- Written for mobman's tests: a differential drive carrying an arm with a continuous roll joint, a
     gripper whose right finger mimics the left (multiplier -1), a two-stage telescoping mast (coupled by
     a scenario), joint damping and friction on a wheel and on the roll joint, and wheels without effort
     or velocity limits. The left finger's lower limit (0.01 m) excludes its neutral value 0. -->
<robot name="joints_arm">
 <link name="base_link"><inertial><origin xyz="0.05 0 0.1"/><mass value="20"/><inertia ixx="0.5" iyy="0.6" izz="0.7" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <link name="wheel_l"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial><collision><geometry><cylinder radius="0.1" length="0.04"/></geometry></collision></link>
 <link name="wheel_r"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial><collision><geometry><cylinder radius="0.1" length="0.04"/></geometry></collision></link>
 <joint name="wheel_l_joint" type="continuous"><parent link="base_link"/><child link="wheel_l"/><origin xyz="0 0.25 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><dynamics damping="0.3" friction="0.8"/></joint>
 <joint name="wheel_r_joint" type="continuous"><parent link="base_link"/><child link="wheel_r"/><origin xyz="0 -0.25 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/></joint>
 <link name="shoulder"><inertial><origin xyz="0 0 0.05"/><mass value="2"/><inertia ixx="0.01" iyy="0.01" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <joint name="pan_joint" type="revolute"><parent link="base_link"/><child link="shoulder"/><origin xyz="0.1 0 0.3"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="50" velocity="2"/></joint>
 <link name="upper_arm"><inertial><origin xyz="0.15 0 0"/><mass value="1.5"/><inertia ixx="0.002" iyy="0.012" izz="0.012" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <joint name="lift_joint" type="revolute"><parent link="shoulder"/><child link="upper_arm"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="80" velocity="2"/></joint>
 <link name="forearm"><inertial><origin xyz="0.1 0.02 0.01"/><mass value="1"/><inertia ixx="0.02" iyy="0.006" izz="0.005" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <joint name="roll_joint" type="continuous"><parent link="upper_arm"/><child link="forearm"/><origin xyz="0.3 0 0"/><axis xyz="1 0 0"/><limit effort="20" velocity="4"/><dynamics damping="0.2" friction="0.1"/></joint>
 <link name="palm"><inertial><origin xyz="0.03 0 0"/><mass value="0.4"/><inertia ixx="0.0005" iyy="0.0005" izz="0.0005" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <joint name="wrist_joint" type="revolute"><parent link="forearm"/><child link="palm"/><origin xyz="0.2 0 0"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="10" velocity="3"/></joint>
 <link name="finger_l"><inertial><origin xyz="0.02 0 0"/><mass value="0.1"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <link name="finger_r"><inertial><origin xyz="0.02 0 0"/><mass value="0.15"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <joint name="finger_l_joint" type="prismatic"><parent link="palm"/><child link="finger_l"/><origin xyz="0.06 0 0"/><axis xyz="0 1 0"/><limit lower="0.01" upper="0.04" effort="20" velocity="0.1"/></joint>
 <joint name="finger_r_joint" type="prismatic"><parent link="palm"/><child link="finger_r"/><origin xyz="0.06 0 0"/><axis xyz="0 1 0"/><limit lower="-0.03" upper="0" effort="20" velocity="0.05"/><mimic joint="finger_l_joint" multiplier="-1" offset="0"/><dynamics friction="0.5"/></joint>
 <link name="mast_1"><inertial><origin xyz="0 0 0.2"/><mass value="3"/><inertia ixx="0.05" iyy="0.05" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <link name="mast_2"><inertial><origin xyz="0 0 0.2"/><mass value="2"/><inertia ixx="0.03" iyy="0.03" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <joint name="mast_1_joint" type="prismatic"><parent link="base_link"/><child link="mast_1"/><origin xyz="-0.15 0 0.2"/><axis xyz="0 0 1"/><limit lower="0" upper="0.5" effort="400" velocity="0.3"/></joint>
 <joint name="mast_2_joint" type="prismatic"><parent link="mast_1"/><child link="mast_2"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="0" upper="0.5" effort="300" velocity="0.3"/></joint>
</robot>
