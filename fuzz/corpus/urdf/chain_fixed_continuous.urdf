<?xml version="1.0"?>
<robot name="chain">
  <link name="base">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0.3"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="l1">
    <inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="l2"/>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1" rpy="0.1 0 -1.5"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/><origin xyz="0.2 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="fixed_tool" type="fixed"><parent link="l2"/><child link="tool"/><origin xyz="0.05 0 0"/><axis xyz="1 0 0"/></joint>
</robot>
