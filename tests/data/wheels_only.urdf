<robot name="w">
 <link name="base"><inertial><mass value="10"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <link name="wl"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial><collision><geometry><cylinder radius="0.1" length="0.05"/></geometry></collision></link>
 <link name="wr"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial><collision><geometry><cylinder radius="0.1" length="0.05"/></geometry></collision></link>
 <joint name="jl" type="continuous"><parent link="base"/><child link="wl"/><origin xyz="0 0.2 0" rpy="-1.5708 0 0"/><axis xyz="0 0 1"/></joint>
 <joint name="jr" type="continuous"><parent link="base"/><child link="wr"/><origin xyz="0 -0.2 0" rpy="-1.5708 0 0"/><axis xyz="0 0 1"/></joint>
</robot>
